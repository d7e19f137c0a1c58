#!/usr/bin/env bash
# docs/results.md, every table, from the shipped configs and seeds: builds clasp-eval with the
# heads and runs `clasp-eval all --spec deploy/configs/results.json --train-missing`
# (models/caption/results_page.h). The spec names every model file, one per training seed, and
# the command that writes it; whatever is missing is trained first, in the spec's order (hours on
# the 2-core machine: deploy/train-default.sh, train-seq2seq.sh and train-joint.sh three seeds
# each, joint-heads.sh, heads-seed.sh full and caption, and Table (A)'s small joint runs,
# ~25 min in-process). Once they all exist the evaluation takes ~5 min.
#   bash deploy/results.sh [BUILD_DIR]   (default build dir: build-caption)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build-caption}"
source "$ROOT/deploy/build-tools.sh"
build_tools "$BUILD" ON clasp-eval clasp-sim clasp-eval-aux
export OMP_NUM_THREADS=1  # Table (A)'s in-process training is bit-reproducible on one thread
"$BUILD/models/clasp-eval" all --spec "$ROOT/deploy/configs/results.json" --train-missing
