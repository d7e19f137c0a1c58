#!/usr/bin/env bash
# One of the project's fixed dataset splits (experiments/scripts/splits.sh), generated into DIR
# unless there:
#   bash experiments/scripts/split.sh train|unseen|fresh DIR
# Env: CLASP_BUILD_DIR (build). experiments/reproduce.sh calls it for the evaluation splits.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
NAME="${1:?usage: split.sh train|unseen|fresh DIR}"
DIR="${2:?usage: split.sh train|unseen|fresh DIR}"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
source "$ROOT/experiments/scripts/build-tools.sh"
build_tools "$BUILD" clasp-sim
source "$ROOT/experiments/scripts/splits.sh"
case "$NAME" in
  train|unseen|fresh) "${NAME}_split" "$BUILD/sim/clasp-sim" "$DIR" ;;
  *) echo "split.sh: NAME must be train, unseen or fresh, got '$NAME'" >&2; exit 2 ;;
esac
