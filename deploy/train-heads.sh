#!/usr/bin/env bash
# Trains the captioner, behaviour generator and prior on the shipped CLASP encoder (frozen) and
# writes them INTO the shipped model file, so deploy/data/clasp-default.model is one file with
# everything the daemon serves (docs/captioning.md, "Shipped model").
#   bash deploy/train-heads.sh [BUILD_DIR]      (default build dir: build-caption)
# Steps (seeds fixed, one thread, so the heads are bit-reproducible for a given model):
#   1. clasp-sim generate, unless present (deploy/splits.sh): the encoder's own training set
#      (out/models/default/train: train split, 160000 episodes, seed 1001; the heads trained on its
#      first 20000 until session 13) and the unseen split (300 episodes, seed 2002, its test set)
#   2. clasp-eval-aux train with deploy/configs/aux-default.json on the frozen shipped encoder
#      (the LM on the grammar corpus, the mapper on behaviour and text embeddings, the prior on
#      behaviour embeddings, then the policy on the clean and 10000
#      noise-injected demonstrations from text and behaviour embeddings, then the done head on the
#      same pairs; ~7 min wall on 160000 episodes, 1.3 min of it loading and embedding them;
#      docs/captioning.md "Session 13")
#   3. clasp-eval-aux bundle: encoder + heads -> deploy/data/clasp-default.model (in place; the
#      encoder's tensors are unchanged, a re-run replaces the heads)
#   4. clasp-eval-aux caption on unseen: the shipped captioner's accuracy, in the order the daemon
#      serves (the config's "caption" section: the n-best re-ranked in the aligned space)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build-caption}"
OUT="$ROOT/out/heads"
AUX="$BUILD/models/caption/clasp-eval-aux"
SIM="$BUILD/sim/clasp-sim"
MODEL="$ROOT/deploy/data/clasp-default.model"
source "$ROOT/deploy/build-tools.sh"
build_tools "$BUILD" ON clasp-sim clasp-eval-aux
source "$ROOT/deploy/splits.sh"
export OMP_NUM_THREADS=1
TRAIN="$ROOT/out/models/default/train"
mkdir -p "$OUT"
train_split "$SIM" "$TRAIN"
unseen_split "$SIM" "$OUT/unseen"
"$AUX" train --model "$MODEL" --data "$TRAIN" --out "$OUT/heads.aux" --config "$ROOT/deploy/configs/aux-default.json"
"$AUX" bundle --model "$MODEL" --aux "$OUT/heads.aux" --out "$MODEL"
"$AUX" caption --model "$MODEL" --data "$OUT/unseen" --beam 5
