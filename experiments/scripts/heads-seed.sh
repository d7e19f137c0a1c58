#!/usr/bin/env bash
# The heads of one training seed on a frozen encoder, from experiments/configs/heads-default.json
# at --seed SEED (seed 1 is what experiments/scripts/train-heads.sh bundles into the shipped file):
#   full     the captioner, generator, prior and done head, bundled with the encoder into OUT, a
#            model file (Table III's shipped-heads rows, seeds 2-3; ~7 min on one thread);
#   caption  the LM and mapper alone into OUT, a heads file (Table II's rows that are no bundle of
#            their own: the shipped encoder's seeds 2-3, the deterministic encoder's 1-3): the
#            generator, prior and done head off, the LM and mapper trained exactly as in the full
#            heads (the other heads draw from streams of their own); ~3.5 min.
#   bash experiments/scripts/heads-seed.sh full|caption MODEL SEED OUT
# Env: CLASP_BUILD_DIR (build).
# Writes OUT.train.log beside OUT (and, for full, OUT without ".model" + ".aux": the heads alone).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
USAGE="usage: heads-seed.sh full|caption MODEL SEED OUT"
KIND="${1:?$USAGE}"
MODEL="${2:?$USAGE}"
SEED="${3:?$USAGE}"
OUT="${4:?$USAGE}"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
[[ -f "$MODEL" ]] || { echo "heads-seed.sh: no model file '$MODEL'" >&2; exit 2; }
case "$KIND" in
  full) [[ "$OUT" == *.model ]] || { echo "heads-seed.sh: full heads go into a .model file" >&2; exit 2; } ;;
  caption) ;;
  *) echo "heads-seed.sh: $USAGE" >&2; exit 2 ;;
esac
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
source "$ROOT/experiments/scripts/splits.sh"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set: the encoders' own
train_split "$SIM" "$TRAIN"
mkdir -p "$(dirname "$OUT")"
CONFIG="$ROOT/experiments/configs/heads-default.json"
if [[ "$KIND" == caption ]]; then
  CONFIG="$OUT.config.json"
  jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_policy = 0 |
      .train.prior_steps = 0 | .train.done_steps = 0' "$ROOT/experiments/configs/heads-default.json" > "$CONFIG"
  "$HEADS" train --model "$MODEL" --data "$TRAIN" --out "$OUT.tmp" --config "$CONFIG" --seed "$SEED" \
    2> "$OUT.train.log"
  mv "$OUT.tmp" "$OUT"
else
  BASE="${OUT%.model}"
  "$HEADS" train --model "$MODEL" --data "$TRAIN" --out "$BASE.aux" --config "$CONFIG" --seed "$SEED" \
    2> "$OUT.train.log"
  "$HEADS" bundle --model "$MODEL" --heads "$BASE.aux" --out "$OUT.tmp" 2>> "$OUT.train.log"
  mv "$OUT.tmp" "$OUT"
fi
