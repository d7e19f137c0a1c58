#!/usr/bin/env bash
# CLASP trained jointly with its heads by the paper's total loss b1 L_align + b2 L_caption + b3 L_pi
# (1, 1, 1) at the shipped encoder's budget (session 16; docs/captioning.md, "Session 16"): the
# distributional recipe (deploy/configs/clasp-distributional.json: the 160000 train-split episodes
# x 12 epochs = 14.9k steps of 128) with its near-miss text negatives (NEGATIVES "plain": without),
# and the shipped heads' LM, mapper and policy sizes (deploy/configs/aux-default.json, its
# prior and done head off). Table (A) of docs/results.md gives such runs 775 steps; this is the
# encoders' own budget, 15-25 min per seed on one thread.
#   bash deploy/train-joint.sh [BUILD_DIR] [SEED] [NEGATIVES]   (defaults: build-caption, 1, negatives)
# Writes out/joint/joint160k-neg[-sN].model (encoder + captioner + policy; Table II's joint row)
# and its epoch log, then prints its captions on the unseen split at Table II's beam (64).
# Table III needs a prior and a done head on top: bash deploy/joint-heads.sh MODEL.
# NEGATIVES "plain": no near-miss negatives (chosen against on the validation split: docs/
# captioning.md, "Session 16"), writing out/joint/joint160k[-sN].model; "curriculum": the
# negatives from epoch 7 on, after 6 plain epochs (as clasp-deterministic.json does), writing
# out/joint/joint160k-cur[-sN].model.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build-caption}"
SEED="${2:-1}"
OUT="$ROOT/out/joint"
NEGATIVES="${3:-negatives}"
case "$NEGATIVES" in
  plain) NAME="joint160k"; PATCH='.train.text_negatives = 0 | .train.text_negatives_after = 0' ;;
  negatives) NAME="joint160k-neg"; PATCH='.' ;;
  curriculum) NAME="joint160k-cur"; PATCH='.train.text_negatives_after = 6' ;;
  *) echo "train-joint.sh: NEGATIVES must be plain, negatives or curriculum, got '$NEGATIVES'" >&2
     exit 2 ;;
esac
[[ "$SEED" == 1 ]] || NAME="$NAME-s$SEED"
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
source "$ROOT/deploy/splits.sh"
TRAIN="$ROOT/out/models/default/train"
mkdir -p "$OUT" "$ROOT/out/heads"
train_split "$SIM" "$TRAIN"
unseen_split "$SIM" "$ROOT/out/heads/unseen"
jq "$PATCH" "$ROOT/deploy/configs/clasp-distributional.json" > "$OUT/$NAME.clasp.json"
jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_align = 1 |
    .train.beta_caption = 1 | .train.beta_policy = 1 | .train.prior_steps = 0 | .train.done_steps = 0' \
  "$ROOT/deploy/configs/aux-default.json" > "$OUT/$NAME.aux.json"
"$AUX" joint --config "$OUT/$NAME.clasp.json" --aux-config "$OUT/$NAME.aux.json" --data "$TRAIN" \
  --out "$OUT/$NAME.model.tmp" --seed "$SEED"
mv "$OUT/$NAME.model.tmp" "$OUT/$NAME.model"
[[ -f "$OUT/$NAME.model.tmp.log.jsonl" ]] && mv "$OUT/$NAME.model.tmp.log.jsonl" "$OUT/$NAME.model.log.jsonl"
"$AUX" caption --model "$OUT/$NAME.model" --data "$ROOT/out/heads/unseen" --beam 64
