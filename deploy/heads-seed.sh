#!/usr/bin/env bash
# The heads of one training seed on a frozen encoder, bundled with it into one model file: the
# captioner, generator, prior and done head of deploy/configs/aux-default.json at --seed SEED
# (seed 1 is what deploy/train-heads.sh bundles into the shipped file). ~7 min on one thread.
#   bash deploy/heads-seed.sh MODEL SEED OUT_MODEL [BUILD_DIR]   (default build dir: build-caption)
# Writes OUT_MODEL without ".model" + ".aux" (the heads alone) and ".train.log" beside it.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
USAGE="usage: heads-seed.sh MODEL SEED OUT_MODEL [BUILD_DIR]"
MODEL="${1:?$USAGE}"
SEED="${2:?$USAGE}"
OUT="${3:?$USAGE}"
BUILD="${4:-$ROOT/build-caption}"
[[ -f "$MODEL" && "$OUT" == *.model ]] || { echo "heads-seed.sh: $USAGE" >&2; exit 2; }
BASE="${OUT%.model}"
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
source "$ROOT/deploy/splits.sh"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set since session 13
train_split "$SIM" "$TRAIN"
mkdir -p "$(dirname "$OUT")"
"$AUX" train --model "$MODEL" --data "$TRAIN" --out "$BASE.aux" \
  --config "$ROOT/deploy/configs/aux-default.json" --seed "$SEED" 2> "$BASE.train.log"
"$AUX" bundle --model "$MODEL" --aux "$BASE.aux" --out "$OUT.tmp" 2>> "$BASE.train.log"
mv "$OUT.tmp" "$OUT"
