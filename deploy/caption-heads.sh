#!/usr/bin/env bash
# Caption-only heads on a frozen encoder: Table II's rows that are not a bundle of their own (the
# shipped encoder's heads seeds 2-3, the deterministic encoder's seeds 1-3). The config is
# deploy/configs/aux-default.json with the generator, prior and done head off; its LM and mapper
# train exactly as in the full heads (the other heads draw from streams of their own). ~3.5 min,
# 1.3 of it loading the 160k training episodes.
#   bash deploy/caption-heads.sh ENCODER SEED OUT_AUX [BUILD_DIR]   (default build dir: build-caption)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
USAGE="usage: caption-heads.sh ENCODER SEED OUT_AUX [BUILD_DIR]"
ENCODER="${1:?$USAGE}"
SEED="${2:?$USAGE}"
OUT="${3:?$USAGE}"
BUILD="${4:-$ROOT/build-caption}"
[[ -f "$ENCODER" ]] || { echo "caption-heads.sh: no model file '$ENCODER'" >&2; exit 2; }
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
source "$ROOT/deploy/splits.sh"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set since session 13
train_split "$SIM" "$TRAIN"
mkdir -p "$(dirname "$OUT")"
jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_policy = 0 |
    .train.prior_steps = 0 | .train.done_steps = 0' "$ROOT/deploy/configs/aux-default.json" \
  > "$OUT.config.json"
"$AUX" train --model "$ENCODER" --data "$TRAIN" --out "$OUT.tmp" --config "$OUT.config.json" \
  --seed "$SEED" 2> "$OUT.train.log"
mv "$OUT.tmp" "$OUT"
