#!/usr/bin/env bash
# The heads of one training seed on a frozen encoder, from deploy/configs/aux-default.json at
# --seed SEED (seed 1 is what deploy/train-heads.sh bundles into the shipped file):
#   full     the captioner, generator, prior and done head, bundled with the encoder into OUT, a
#            model file (Table III's shipped-heads rows, seeds 2-3; ~7 min on one thread);
#   caption  the LM and mapper alone into OUT, a heads file (Table II's rows that are no bundle of
#            their own: the shipped encoder's seeds 2-3, the deterministic encoder's 1-3): the
#            generator, prior and done head off, the LM and mapper trained exactly as in the full
#            heads (the other heads draw from streams of their own); ~3.5 min.
#   bash deploy/heads-seed.sh full|caption MODEL SEED OUT [BUILD_DIR]   (default: build-caption)
# Writes OUT.train.log beside OUT (and, for full, OUT without ".model" + ".aux": the heads alone).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
USAGE="usage: heads-seed.sh full|caption MODEL SEED OUT [BUILD_DIR]"
KIND="${1:?$USAGE}"
MODEL="${2:?$USAGE}"
SEED="${3:?$USAGE}"
OUT="${4:?$USAGE}"
BUILD="${5:-$ROOT/build-caption}"
[[ -f "$MODEL" ]] || { echo "heads-seed.sh: no model file '$MODEL'" >&2; exit 2; }
case "$KIND" in
  full) [[ "$OUT" == *.model ]] || { echo "heads-seed.sh: full heads go into a .model file" >&2; exit 2; } ;;
  caption) ;;
  *) echo "heads-seed.sh: $USAGE" >&2; exit 2 ;;
esac
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
source "$ROOT/deploy/splits.sh"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set since session 13
train_split "$SIM" "$TRAIN"
mkdir -p "$(dirname "$OUT")"
CONFIG="$ROOT/deploy/configs/aux-default.json"
if [[ "$KIND" == caption ]]; then
  CONFIG="$OUT.config.json"
  jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_policy = 0 |
      .train.prior_steps = 0 | .train.done_steps = 0' "$ROOT/deploy/configs/aux-default.json" > "$CONFIG"
  "$AUX" train --model "$MODEL" --data "$TRAIN" --out "$OUT.tmp" --config "$CONFIG" --seed "$SEED" \
    2> "$OUT.train.log"
  mv "$OUT.tmp" "$OUT"
else
  BASE="${OUT%.model}"
  "$AUX" train --model "$MODEL" --data "$TRAIN" --out "$BASE.aux" --config "$CONFIG" --seed "$SEED" \
    2> "$OUT.train.log"
  "$AUX" bundle --model "$MODEL" --aux "$BASE.aux" --out "$OUT.tmp" 2>> "$OUT.train.log"
  mv "$OUT.tmp" "$OUT"
fi
