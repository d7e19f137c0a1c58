#!/usr/bin/env bash
# The Seq2Seq baseline of Table II (B) at the shipped heads' budget (docs/captioning.md, "Captions
# (session 6)"): a behaviour encoder trained by the caption loss alone straight into the frozen
# decoder, no aligned space (no text encoder, no L_align), on the data the heads trained on until
# session 13 (the first 20000 train-split episodes, out/heads/train).
#   bash deploy/train-seq2seq.sh [BUILD_DIR] [SEED] [BUDGET]   (defaults: build-caption, training
#     seed 1, budget "heads"; seed 1 writes out/seq2seq/seq2seq.model, seed N
#     out/seq2seq/seq2seq-sN.model)
#   BUDGET "encoder" (session 11): the CLASP encoders' own data and steps instead, the 160000
#     train-split episodes of deploy/train-default.sh (out/models/default/train) x 12 epochs =
#     14.9k steps of 128, 15-30 min per seed on one thread; writes out/seq2seq/seq2seq160k[-sN].model
#   BUDGET "encoder24" (sessions 16-17's Seq2Seq row): the same data x 24 epochs = 29.7k
#     steps, twice the CLASP encoders' (the caption loss was still falling at epoch 12 on every
#     seed; docs/captioning.md, "Session 16"), 25-40 min per seed; writes
#     out/seq2seq/seq2seq160k-e24[-sN].model
#   BUDGET "encoder36" (session 18, Table II's Seq2Seq row): 36 epochs = 44.6k steps (the loss
#     was still falling at epoch 24 on every seed; validation exact 27.1 -> 29.8 % on the
#     three-seed mean), 40-60 min per seed alone, 80 with three side by side; writes
#     out/seq2seq/seq2seq160k-e36[-sN].model
# Steps (seeds fixed, one thread, so the run is bit-reproducible):
#   1. clasp-sim generate: that train set (20000 episodes, seed 1001) and unseen (300,
#      seed 2002) splits, unless present
#   2. clasp-eval-aux joint with betas (0, 1, 0): the deterministic encoder's architecture and
#      recipe (deploy/configs/clasp-deterministic.json: 12 epochs, batches of 128) at AdamW lr
#      0.001 since session 14 (the distributional encoder's; of 0.0005 / 0.001 / 0.002 on seed 1,
#      the lowest final training caption loss, 0.513 / 0.478 / 0.484: docs/captioning.md,
#      "Session 14"; the heads-budget figures of sessions 10-13 are at 0.0005) + the shipped
#      captioner's LM and mapper sizes and LM pre-training (deploy/configs/aux-seq2seq.json: 3000 LM
#      steps on the grammar corpus), so ~230k caption rows against the shipped mapper's 8000 x 32;
#      since session 15 it learns, as the shipped mapper, one phrasing per command
#      (train.caption_target "canonical": docs/captioning.md, "Session 15")
#   3. clasp-eval-aux caption on unseen, beam 5 (the beam's best: there is no text side to re-rank
#      against)
# Not part of train-heads.sh: it trains a model of its own (out/seq2seq/seq2seq.model).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build-caption}"
SEED="${2:-1}"
BUDGET="${3:-heads}"
HEADS="$ROOT/out/heads"
OUT="$ROOT/out/seq2seq"
case "$BUDGET" in
  heads) TRAIN="$HEADS/train"; NAME="seq2seq" ;;
  encoder) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k"; EPOCHS=12 ;;
  encoder24) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k-e24"; EPOCHS=24 ;;
  encoder36) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k-e36"; EPOCHS=36 ;;
  *) echo "train-seq2seq.sh: BUDGET must be heads, encoder, encoder24 or encoder36, got '$BUDGET'" >&2; exit 2 ;;
esac
[[ "$SEED" == 1 ]] || NAME="$NAME-s$SEED"
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
source "$ROOT/deploy/splits.sh"
mkdir -p "$OUT" "$HEADS"
if [[ "$BUDGET" == heads ]]; then  # the old 20k heads set: a prefix of the 160k split
  [[ -f "$TRAIN/episodes.bin" ]] || "$SIM" generate --split train --episodes 20000 --seed 1001 --out "$TRAIN" --threads 2
else
  train_split "$SIM" "$TRAIN"
fi
unseen_split "$SIM" "$HEADS/unseen"
# Seq2Seq has no text side, so the deterministic config's near-miss text negatives (and their
# curriculum) do not apply.
jq --argjson epochs "${EPOCHS:-12}" \
  'del(.train.text_negatives, .train.text_negatives_after) | .train.lr = 0.001 | .train.epochs = $epochs' \
  "$ROOT/deploy/configs/clasp-deterministic.json" > "$OUT/$NAME.encoder.json"
"$AUX" joint --config "$OUT/$NAME.encoder.json" \
  --aux-config "$ROOT/deploy/configs/aux-seq2seq.json" --data "$TRAIN" --out "$OUT/$NAME.model" --seed "$SEED"
"$AUX" caption --model "$OUT/$NAME.model" --data "$HEADS/unseen" --beam 5 --decoded
