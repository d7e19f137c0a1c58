#!/usr/bin/env bash
# The Seq2Seq baseline of Table II (B) (docs/captioning.md, docs/notebook.md): a behaviour encoder
# trained by the caption loss alone straight into the frozen decoder, no aligned space (no text
# encoder, no L_align). BUDGET "heads" trains on the first 20000 train-split episodes
# (out/heads/train), the heads' earlier training set.
#   bash experiments/scripts/train-seq2seq.sh [SEED] [BUDGET]   (defaults: training seed 1,
#     budget "heads"; seed 1 writes out/seq2seq/seq2seq.model, seed N out/seq2seq/seq2seq-sN.model)
# Env: CLASP_BUILD_DIR (build).
#   BUDGET "encoder": the CLASP encoders' own data and steps instead, the 160000 train-split
#     episodes of experiments/scripts/train-default.sh (out/models/default/train) x 12 epochs =
#     14.9k steps of 128, 15-30 min per seed on one thread; writes out/seq2seq/seq2seq160k[-sN].model
#   BUDGET "encoder24": the same data x 24 epochs = 29.7k steps, twice the CLASP encoders' (the
#     caption loss was still falling at epoch 12 on every seed), 25-40 min per seed; writes
#     out/seq2seq/seq2seq160k-e24[-sN].model
#   BUDGET "encoder36" (Table II's Seq2Seq row): 36 epochs = 44.6k steps (the loss was still
#     falling at epoch 24 on every seed; validation exact 27.1 -> 29.8 % on the three-seed mean),
#     40-60 min per seed alone, 80 with three side by side; writes
#     out/seq2seq/seq2seq160k-e36[-sN].model
# Steps (seeds fixed, one thread, so the run is bit-reproducible):
#   1. clasp-sim generate: that train set (20000 episodes, seed 1001) and unseen (300,
#      seed 2002) splits, unless present
#   2. clasp-heads joint with betas (0, 1, 0): the deterministic encoder's architecture and
#      recipe (experiments/configs/clasp-deterministic.json: 12 epochs, batches of 128) at AdamW
#      lr 0.001 (the distributional encoder's; of 0.0005 / 0.001 / 0.002 on seed 1, the lowest
#      final training caption loss, 0.513 / 0.478 / 0.484) + the shipped captioner's LM and mapper
#      sizes and LM pre-training (experiments/configs/heads-seq2seq.json: 3000 LM steps on the
#      grammar corpus), so ~230k caption rows against the shipped mapper's 8000 x 32; it learns,
#      as the shipped mapper, one phrasing per command (train.caption_target "canonical")
#   3. clasp-eval caption on unseen, beam 5 (the beam's best: there is no text side to re-rank
#      against)
# Not part of train-heads.sh: it trains a model of its own (out/seq2seq/seq2seq.model).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
SEED="${1:-1}"
BUDGET="${2:-heads}"
DATA="$ROOT/out/heads"
OUT="$ROOT/out/seq2seq"
case "$BUDGET" in
  heads) TRAIN="$DATA/train"; NAME="seq2seq" ;;
  encoder) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k"; EPOCHS=12 ;;
  encoder24) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k-e24"; EPOCHS=24 ;;
  encoder36) TRAIN="$ROOT/out/models/default/train"; NAME="seq2seq160k-e36"; EPOCHS=36 ;;
  *) echo "train-seq2seq.sh: BUDGET must be heads, encoder, encoder24 or encoder36, got '$BUDGET'" >&2; exit 2 ;;
esac
[[ "$SEED" == 1 ]] || NAME="$NAME-s$SEED"
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
source "$ROOT/experiments/scripts/splits.sh"
mkdir -p "$OUT" "$DATA"
if [[ "$BUDGET" == heads ]]; then  # the old 20k heads set: a prefix of the 160k split
  [[ -f "$TRAIN/episodes.bin" ]] || "$SIM" generate --split train --episodes 20000 --seed 1001 --out "$TRAIN" --threads 2
else
  train_split "$SIM" "$TRAIN"
fi
unseen_split "$SIM" "$DATA/unseen"
# Seq2Seq has no text side, so the deterministic config's near-miss text negatives (and their
# curriculum) do not apply.
jq --argjson epochs "${EPOCHS:-12}" \
  'del(.train.text_negatives, .train.text_negatives_after) | .train.lr = 0.001 | .train.epochs = $epochs' \
  "$ROOT/experiments/configs/clasp-deterministic.json" > "$OUT/$NAME.encoder.json"
"$HEADS" joint --config "$OUT/$NAME.encoder.json" \
  --heads-config "$ROOT/experiments/configs/heads-seq2seq.json" --data "$TRAIN" --out "$OUT/$NAME.model" --seed "$SEED"
"$EVAL" caption --model "$OUT/$NAME.model" --data "$DATA/unseen" --beam 5 --decoded
