#!/usr/bin/env bash
# The Seq2Seq baseline of Table II (B) at the shipped heads' budget (docs/captioning.md, "Captions
# (session 6)"): a behaviour encoder trained by the caption loss alone straight into the frozen
# decoder, no aligned space (no text encoder, no L_align), on the same data as deploy/train-heads.sh.
#   bash deploy/train-seq2seq.sh [BUILD_DIR] [SEED]   (defaults: build-caption, training seed 1;
#     seed 1 writes out/seq2seq/seq2seq.model, seed N out/seq2seq/seq2seq-sN.model)
# Steps (seeds fixed, one thread, so the run is bit-reproducible):
#   1. clasp-sim generate: train-heads.sh's train (20000 episodes, seed 1001) and unseen (300,
#      seed 2002) splits, unless present
#   2. clasp-eval-aux joint with betas (0, 1, 0): the deterministic encoder's architecture and
#      recipe (deploy/configs/clasp-deterministic.json: 12 epochs, batches of 128) + the shipped
#      captioner's LM and mapper sizes and LM pre-training (deploy/configs/aux-seq2seq.json: 3000 LM
#      steps on the grammar corpus), so ~230k caption rows against the shipped mapper's 8000 x 32
#   3. clasp-eval-aux caption on unseen, beam 5 (the beam's best: there is no text side to re-rank
#      against)
# Not part of train-heads.sh: it trains a model of its own (out/seq2seq/seq2seq.model).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build-caption}"
SEED="${2:-1}"
HEADS="$ROOT/out/heads"
OUT="$ROOT/out/seq2seq"
NAME="seq2seq"
[[ "$SEED" == 1 ]] || NAME="seq2seq-s$SEED"
AUX="$BUILD/models/caption/clasp-eval-aux"
SIM="$BUILD/sim/clasp-sim"
source "$ROOT/deploy/build-tools.sh"
build_tools "$BUILD" ON clasp-sim clasp-eval-aux
export OMP_NUM_THREADS=1
mkdir -p "$OUT" "$HEADS"
[[ -f "$HEADS/train/episodes.bin" ]] || "$SIM" generate --split train --episodes 20000 --seed 1001 --out "$HEADS/train" --threads 2
[[ -f "$HEADS/unseen/episodes.bin" ]] || "$SIM" generate --split unseen --episodes 300 --seed 2002 --out "$HEADS/unseen" --threads 2
"$AUX" joint --config "$ROOT/deploy/configs/clasp-deterministic.json" \
  --aux-config "$ROOT/deploy/configs/aux-seq2seq.json" --data "$HEADS/train" --out "$OUT/$NAME.model" --seed "$SEED"
"$AUX" caption --model "$OUT/$NAME.model" --data "$HEADS/unseen" --beam 5 --decoded
