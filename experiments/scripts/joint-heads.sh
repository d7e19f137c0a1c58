#!/usr/bin/env bash
# Completes a jointly trained model (experiments/scripts/train-joint.sh) for Table III: the
# paper's total loss trains CLASP, its captioner and its policy, not the behaviour prior or the
# done head (the stop rule beyond the paper), so these two are trained afterwards on its frozen
# encoder with the shipped heads' settings (experiments/configs/heads-default.json), as Table
# (A)'s runs do, but for the prior's budget: 15000 steps instead of 1500 (on the validation
# layouts, evaluation seeds 21-23, the joint prior's useful rate 86.7 -> 88.8 %, where no sampling
# setting moved it by a point; docs/notebook.md). The model's own captioner and policy are kept.
#   bash experiments/scripts/joint-heads.sh MODEL [STAGES]   (default STAGES: done,prior)
# Env: CLASP_BUILD_DIR (build).
# STAGES policy,prior also replaces the policy (and the done head after it): for a model trained
# with L_pi off (train-joint.sh 1 no-policy18), whose own policy is untrained.
# Writes MODEL without its ".model" suffix + ".full.model" (encoder + captioner + policy + prior +
# done head; 1-2 min, most of it embedding the 160k training episodes) and + ".heads.json" (the
# config it trained them with). `clasp-eval all` measures Table III's joint row on the three
# seeds' files; bash experiments/scripts/table3.sh FULL_MODEL OUT_DIR gives every Table III cell
# for one.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
MODEL="${1:?usage: joint-heads.sh MODEL [STAGES]}"
STAGES="${2:-done,prior}"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
[[ "$STAGES" == done,prior || "$STAGES" == policy,prior ]] ||
  { echo "joint-heads.sh: STAGES must be done,prior or policy,prior, got '$STAGES'" >&2; exit 2; }
[[ "$MODEL" == *.model && -f "$MODEL" ]] || { echo "joint-heads.sh: no model file '$MODEL'" >&2; exit 2; }
BASE="${MODEL%.model}"
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
CONFIG="$BASE.heads.json.tmp"  # renamed with the model, so it marks a completed run
jq '.train.prior_steps = 15000' "$ROOT/experiments/configs/heads-default.json" > "$CONFIG"
TRAIN="$ROOT/out/models/default/train"
# The done head first: the prior's stop rule (prior.stop_threshold) needs one.
"$HEADS" train --model "$MODEL" --data "$TRAIN" --config "$CONFIG" --init "$MODEL" --only "$STAGES" \
  --out "$BASE.full.aux"
"$HEADS" bundle --model "$MODEL" --heads "$BASE.full.aux" --out "$BASE.full.model.tmp"
mv "$BASE.full.model.tmp" "$BASE.full.model"
mv "$CONFIG" "$BASE.heads.json"
