#!/usr/bin/env bash
# The whole test suite from a fresh Debian 12 machine: install packages, build, run ctest.
#   bash tests/run.sh            everything (unit, e2e, slow)
#   bash tests/run.sh -L unit    the fast before-push set (any ctest arguments pass through)
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
BUILD=${CLASP_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
# Fast DDS leaves shared-memory segments behind when a process is killed; clear stale ones.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
cd "$BUILD"
ctest --output-on-failure "$@"
