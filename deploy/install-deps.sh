#!/usr/bin/env bash
# Installs every Debian 12 package clasp needs. Idempotent; safe to rerun.
#   deploy/install-deps.sh          build, test and run dependencies
#   deploy/install-deps.sh --bench  also the benchmark-only baselines (FAISS, hnswlib, OpenBLAS)
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev            # models, index: dense linear algebra
  libopencv-dev            # frame encoder, image/video I/O, contact sheets, plots
  libfastrtps-dev fastddsgen fastdds-tools   # the wire: Fast DDS 2.9, IDL compiler, shm clean
  libsuitesparse-dev       # CHOLMOD for diffusion re-ranking
  libosmesa6-dev           # offscreen OpenGL renderer
  libbox2d-dev             # planar physics
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  git universal-ctags      # tests/layout: the house rules over the tracked sources
)
BENCH_PACKAGES=(libfaiss-dev libhnswlib-dev libopenblas-dev)

if [[ "${1:-}" == "--bench" ]]; then PACKAGES+=("${BENCH_PACKAGES[@]}"); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
