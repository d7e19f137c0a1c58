#!/usr/bin/env bash
# docs/results.md, every table, from the shipped configs and seeds: the one entry point of the
# reproduction. experiments/configs/results.json names every model file the tables read, one per
# training seed; whatever is missing is trained first, below, in this order (hours on the 2-core
# machine: experiments/scripts/train-default.sh, train-seq2seq.sh and train-joint.sh three seeds
# each, joint-heads.sh, heads-seed.sh full and caption), then `clasp-eval all --train-ablations`
# trains Table (A)'s small joint runs in-process (~25 min) and writes the page
# (experiments/results_page.h). Once every file exists the evaluation takes ~5 min.
#   bash experiments/reproduce.sh
# Env: CLASP_BUILD_DIR (build).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(realpath -m "${CLASP_BUILD_DIR:-$ROOT/build}")"  # absolute: the rules run from ROOT
export CLASP_BUILD_DIR="$BUILD"  # the scripts below build into the same folder
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
cd "$ROOT"

# need FILE COMMAND...: runs COMMAND (from the repository root) unless FILE exists, then checks
# that it does.
need() {
  local file="$1"
  shift
  [[ -e "$file" ]] && return 0
  echo "reproduce: $file is missing: $*" >&2
  "$@"
  [[ -e "$file" ]] || { echo "reproduce: '$*' did not write $file" >&2; exit 1; }
}
# One line per model or data file of results.json, in training order (a file's inputs first).
need out/heads/unseen/episodes.bin bash experiments/scripts/split.sh unseen out/heads/unseen
need out/heads/fresh/episodes.bin bash experiments/scripts/split.sh fresh out/heads/fresh
need out/models/default/clasp-deterministic.model bash experiments/scripts/train-default.sh
need out/results/table2/dist-s2.aux bash experiments/scripts/heads-seed.sh caption deploy/data/clasp-default.model 2 out/results/table2/dist-s2.aux
need out/results/table2/dist-s3.aux bash experiments/scripts/heads-seed.sh caption deploy/data/clasp-default.model 3 out/results/table2/dist-s3.aux
need out/results/table2/det-s1.aux bash experiments/scripts/heads-seed.sh caption out/models/default/clasp-deterministic.model 1 out/results/table2/det-s1.aux
need out/results/table2/det-s2.aux bash experiments/scripts/heads-seed.sh caption out/models/default/clasp-deterministic.model 2 out/results/table2/det-s2.aux
need out/results/table2/det-s3.aux bash experiments/scripts/heads-seed.sh caption out/models/default/clasp-deterministic.model 3 out/results/table2/det-s3.aux
need out/seq2seq/seq2seq160k-e36.model bash experiments/scripts/train-seq2seq.sh 1 encoder36
need out/seq2seq/seq2seq160k-e36-s2.model bash experiments/scripts/train-seq2seq.sh 2 encoder36
need out/seq2seq/seq2seq160k-e36-s3.model bash experiments/scripts/train-seq2seq.sh 3 encoder36
need out/joint/joint160k-cur18.model bash experiments/scripts/train-joint.sh 1 curriculum18
need out/joint/joint160k-cur18-s2.model bash experiments/scripts/train-joint.sh 2 curriculum18
need out/joint/joint160k-cur18-s3.model bash experiments/scripts/train-joint.sh 3 curriculum18
need out/joint/joint160k-cur18.full.model bash experiments/scripts/joint-heads.sh out/joint/joint160k-cur18.model
need out/joint/joint160k-cur18-s2.full.model bash experiments/scripts/joint-heads.sh out/joint/joint160k-cur18-s2.model
need out/joint/joint160k-cur18-s3.full.model bash experiments/scripts/joint-heads.sh out/joint/joint160k-cur18-s3.model
need out/joint/joint160k-cur18-nocap.model bash experiments/scripts/train-joint.sh 1 no-caption18
need out/joint/joint160k-cur18-nocap.captions.aux bash experiments/scripts/heads-seed.sh caption out/joint/joint160k-cur18-nocap.model 1 out/joint/joint160k-cur18-nocap.captions.aux
need out/joint/joint160k-cur18-nocap.full.model bash experiments/scripts/joint-heads.sh out/joint/joint160k-cur18-nocap.model
need out/joint/joint160k-cur18-nopol.model bash experiments/scripts/train-joint.sh 1 no-policy18
need out/joint/joint160k-cur18-nopol.full.model bash experiments/scripts/joint-heads.sh out/joint/joint160k-cur18-nopol.model policy,prior
need out/results/heads-seeds/s2.model bash experiments/scripts/heads-seed.sh full deploy/data/clasp-default.model 2 out/results/heads-seeds/s2.model
need out/results/heads-seeds/s3.model bash experiments/scripts/heads-seed.sh full deploy/data/clasp-default.model 3 out/results/heads-seeds/s3.model

export OMP_NUM_THREADS=1  # Table (A)'s in-process training is bit-reproducible on one thread
"$EVAL" all --spec "$ROOT/experiments/configs/results.json" --train-ablations
