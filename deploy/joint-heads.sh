#!/usr/bin/env bash
# Completes a jointly trained model (deploy/train-joint.sh) for Table III: the paper's total loss
# trains CLASP, its captioner and its policy, not the behaviour prior or the done head (the
# stop rule beyond the paper), so these two are trained afterwards on its frozen encoder with the
# shipped heads' settings (deploy/configs/aux-default.json), as Table (A)'s runs do. The model's
# own captioner and policy are kept as they are.
#   bash deploy/joint-heads.sh MODEL [BUILD_DIR]   (default build dir: build-caption)
# Writes MODEL without its ".model" suffix + ".full.model" (encoder + captioner + policy + prior +
# done head; 1-2 min, most of it embedding the 160k training episodes). deploy/results.sh
# measures Table III's joint row on the three seeds' files; bash deploy/table3.sh FULL_MODEL
# OUT_DIR gives every Table III cell for one of them.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
MODEL="${1:?usage: joint-heads.sh MODEL [BUILD_DIR]}"
BUILD="${2:-$ROOT/build-caption}"
[[ "$MODEL" == *.model && -f "$MODEL" ]] || { echo "joint-heads.sh: no model file '$MODEL'" >&2; exit 2; }
BASE="${MODEL%.model}"
CONFIG="$ROOT/deploy/configs/aux-default.json"
source "$ROOT/deploy/build-tools.sh"
aux_tools "$BUILD"
TRAIN="$ROOT/out/models/default/train"
# The done head first: the prior's stop rule (prior.stop_threshold) needs one.
"$AUX" train --model "$MODEL" --data "$TRAIN" --config "$CONFIG" --init "$MODEL" --only done,prior \
  --out "$BASE.full.aux"
"$AUX" bundle --model "$MODEL" --aux "$BASE.full.aux" --out "$BASE.full.model.tmp"
mv "$BASE.full.model.tmp" "$BASE.full.model"
