#!/usr/bin/env bash
# Trains the captioner, behaviour generator and prior on the shipped CLASP encoder (frozen) and
# writes them INTO the shipped model file, so deploy/data/clasp-default.model is one file with
# everything the daemon serves (docs/captioning.md, "Shipped model").
#   bash experiments/scripts/train-heads.sh
# Env: CLASP_BUILD_DIR (build).
# Steps (seeds fixed, one thread, so the heads are bit-reproducible for a given model):
#   1. clasp-sim generate, unless present (experiments/scripts/splits.sh): the encoder's own
#      training set (out/models/default/train: train split, 160000 episodes, seed 1001) and the
#      unseen split (300 episodes, seed 2002, its test set)
#   2. clasp-heads train with experiments/configs/heads-default.json on the frozen shipped encoder
#      (the LM on the grammar corpus, the mapper on behaviour and text embeddings, the prior on
#      behaviour embeddings, then the policy on the clean and 10000
#      noise-injected demonstrations from text and behaviour embeddings, then the done head on the
#      same pairs; ~7 min wall on 160000 episodes, 1.3 min of it loading and embedding them)
#   3. clasp-heads bundle: encoder + heads -> deploy/data/clasp-default.model (in place; the
#      encoder's tensors are unchanged, a re-run replaces the heads)
#   4. clasp-eval caption on unseen: the shipped captioner's accuracy, in the order the daemon
#      serves (the config's "caption" section: the n-best re-ranked in the aligned space)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
OUT="$ROOT/out/heads"
MODEL="$ROOT/deploy/data/clasp-default.model"
source "$ROOT/experiments/scripts/build-tools.sh"
heads_tools "$BUILD"
source "$ROOT/experiments/scripts/splits.sh"
TRAIN="$ROOT/out/models/default/train"
mkdir -p "$OUT"
train_split "$SIM" "$TRAIN"
unseen_split "$SIM" "$OUT/unseen"
"$HEADS" train --model "$MODEL" --data "$TRAIN" --out "$OUT/heads.aux" \
  --config "$ROOT/experiments/configs/heads-default.json"
"$HEADS" bundle --model "$MODEL" --heads "$OUT/heads.aux" --out "$MODEL"
"$EVAL" caption --model "$MODEL" --data "$OUT/unseen" --beam 5
