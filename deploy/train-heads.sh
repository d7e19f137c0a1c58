#!/usr/bin/env bash
# Trains the captioner, behaviour generator and prior on the shipped CLASP encoder (frozen) and
# writes them INTO the shipped model file, so deploy/data/clasp-default.model is one file with
# everything the daemon serves (docs/captioning.md, "Shipped model").
#   bash deploy/train-heads.sh [BUILD_DIR]      (default build dir: build-caption)
# Steps (seeds fixed, one thread, so the heads are bit-reproducible for a given model):
#   1. clasp-sim generate: train split, 20000 episodes, seed 1001 (the first 20000 episodes of
#      deploy/train-default.sh's training set); unseen split, 300 episodes, seed 2002 (its test set)
#   2. clasp-eval-aux train with deploy/configs/aux-default.json on the frozen shipped encoder
#      (the LM on the grammar corpus, the mapper on behaviour and text embeddings, the prior on
#      behaviour embeddings, then the policy on the clean and 10000
#      noise-injected demonstrations from text and behaviour embeddings, then the done head on the
#      same pairs; the session-4 config, whose step counts this one keeps, measured 12 min 18 s
#      wall at load 4-6 and 13 min 32 s at load ~5 on dist12; docs/captioning.md "Shipped model")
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
export OMP_NUM_THREADS=1
mkdir -p "$OUT"
[[ -f "$OUT/train/episodes.bin" ]] || "$SIM" generate --split train --episodes 20000 --seed 1001 --out "$OUT/train" --threads 2
[[ -f "$OUT/unseen/episodes.bin" ]] || "$SIM" generate --split unseen --episodes 300 --seed 2002 --out "$OUT/unseen" --threads 2
"$AUX" train --model "$MODEL" --data "$OUT/train" --out "$OUT/heads.aux" --config "$ROOT/deploy/configs/aux-default.json"
"$AUX" bundle --model "$MODEL" --aux "$OUT/heads.aux" --out "$MODEL"
"$AUX" caption --model "$MODEL" --data "$OUT/unseen" --beam 5
