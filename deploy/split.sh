#!/usr/bin/env bash
# One of the project's fixed dataset splits (deploy/splits.sh), generated into DIR unless there:
#   bash deploy/split.sh train|unseen|fresh DIR [BUILD_DIR]   (default build dir: build-caption)
# The make rules of deploy/configs/results.json (`clasp-eval all --train-missing`) call it.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
NAME="${1:?usage: split.sh train|unseen|fresh DIR [BUILD_DIR]}"
DIR="${2:?usage: split.sh train|unseen|fresh DIR [BUILD_DIR]}"
BUILD="${3:-$ROOT/build-caption}"
source "$ROOT/deploy/build-tools.sh"
build_tools "$BUILD" ON clasp-sim
source "$ROOT/deploy/splits.sh"
case "$NAME" in
  train|unseen|fresh) "${NAME}_split" "$BUILD/sim/clasp-sim" "$DIR" ;;
  *) echo "split.sh: NAME must be train, unseen or fresh, got '$NAME'" >&2; exit 2 ;;
esac
