#!/usr/bin/env bash
# CLASP trained jointly with its heads by the paper's total loss b1 L_align + b2 L_caption + b3 L_pi
# (1, 1, 1) (docs/captioning.md, docs/notebook.md): the distributional recipe
# (experiments/configs/clasp-distributional.json: the 160000 train-split episodes, batch 128) and
# the shipped heads' LM, mapper and policy sizes (experiments/configs/heads-default.json, its
# prior and done head off). Table (A) of docs/notebook.md gives such runs 775 steps; these have
# 14.9k-22.3k.
#   bash experiments/scripts/train-joint.sh [SEED] [VARIANT]   (defaults: 1, curriculum18)
# Env: CLASP_BUILD_DIR (build).
# VARIANT, each writing out/joint/<name>[-sN].model (encoder + captioner + policy) and its epoch log:
#   curriculum18  Table II's joint row (chosen on the validation split): 6 plain epochs, then 12
#                 with the recipe's near-miss text negatives (22.3k steps, 35-45 min per seed on
#                 one thread); joint160k-cur18
#   negatives     the recipe's 12 epochs with the negatives from the start; joint160k-neg
#   curriculum    12 epochs, the negatives after 6 plain ones; joint160k-cur
#   plain         12 epochs without negatives; joint160k
#   no-caption18  curriculum18 with b2 = 0 (L_caption off: the ablation at the row's budget);
#                 joint160k-cur18-nocap. Its mapper is untrained: captions need heads trained on
#                 its frozen encoder (experiments/scripts/heads-seed.sh caption)
#   no-policy18   curriculum18 with b3 = 0 (L_pi off); joint160k-cur18-nopol. Its policy is
#                 untrained: generation needs one trained on its frozen encoder
#                 (experiments/scripts/joint-heads.sh MODEL policy,prior)
# then prints its captions on the unseen split at Table II's beam (64). Table III needs a prior
# and a done head on top: bash experiments/scripts/joint-heads.sh MODEL.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
SEED="${1:-1}"
OUT="$ROOT/out/joint"
VARIANT="${2:-curriculum18}"
HEADS_PATCH='.'
case "$VARIANT" in
  plain) NAME="joint160k"; PATCH='.train.text_negatives = 0 | .train.text_negatives_after = 0' ;;
  negatives) NAME="joint160k-neg"; PATCH='.' ;;
  curriculum) NAME="joint160k-cur"; PATCH='.train.text_negatives_after = 6' ;;
  curriculum18) NAME="joint160k-cur18"; PATCH='.train.text_negatives_after = 6 | .train.epochs = 18' ;;
  no-caption18) NAME="joint160k-cur18-nocap"; PATCH='.train.text_negatives_after = 6 | .train.epochs = 18'
                HEADS_PATCH='.train.beta_caption = 0' ;;
  no-policy18) NAME="joint160k-cur18-nopol"; PATCH='.train.text_negatives_after = 6 | .train.epochs = 18'
               HEADS_PATCH='.train.beta_policy = 0' ;;
  *) echo "train-joint.sh: VARIANT must be curriculum18, no-caption18, no-policy18, negatives, curriculum or plain," \
          "got '$VARIANT'" >&2
     exit 2 ;;
esac
[[ "$SEED" == 1 ]] || NAME="$NAME-s$SEED"
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
source "$ROOT/experiments/scripts/splits.sh"
TRAIN="$ROOT/out/models/default/train"
mkdir -p "$OUT" "$ROOT/out/heads"
train_split "$SIM" "$TRAIN"
unseen_split "$SIM" "$ROOT/out/heads/unseen"
jq "$PATCH" "$ROOT/experiments/configs/clasp-distributional.json" > "$OUT/$NAME.clasp.json"
jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_align = 1 |
    .train.beta_caption = 1 | .train.beta_policy = 1 | .train.prior_steps = 0 | .train.done_steps = 0' \
  "$ROOT/experiments/configs/heads-default.json" | jq "$HEADS_PATCH" > "$OUT/$NAME.aux.json"
"$HEADS" joint --config "$OUT/$NAME.clasp.json" --heads-config "$OUT/$NAME.aux.json" --data "$TRAIN" \
  --out "$OUT/$NAME.model.tmp" --seed "$SEED"
mv "$OUT/$NAME.model.tmp" "$OUT/$NAME.model"
[[ -f "$OUT/$NAME.model.tmp.log.jsonl" ]] && mv "$OUT/$NAME.model.tmp.log.jsonl" "$OUT/$NAME.model.log.jsonl"
[[ "$VARIANT" == no-caption18 ]] || "$EVAL" caption --model "$OUT/$NAME.model" --data "$ROOT/out/heads/unseen" --beam 64
