#!/usr/bin/env bash
# Tables II and III (B) over THREE training seeds of the heads: the captioner, generator and prior
# are trained on the model's frozen encoder with experiments/configs/heads-default.json at --seed
# 1, 2, 3 (seed 1 is the config's own, i.e. what experiments/scripts/train-heads.sh bundles into
# the shipped file: copy that file to OUT_DIR/s1.model to skip retraining it; a seed whose
# OUT_DIR/s<seed>.model exists is not retrained), and each seed's heads are measured on the
# unseen split:
#   - Table II: caption exact-label accuracy (beam 5) in the daemon's order (re-ranked), the
#     beam's own best (--decoded) and retrieval without a decoder (--retrieve); the share of
#     captions that describe the behaviour (LT's oracle, the paper's protocol automated) and the
#     exact label on the held-out label combinations;
#   - Table III at the paper-comparable horizon of 25 steps: useful rate of text-conditioned
#     generation and of the prior (300 unseen layouts x evaluation seeds 1-3 per training seed).
# Prints, per cell, every seed's figure and the mean +- sample sd over the training seeds.
#   bash experiments/scripts/heads-seeds.sh [MODEL] [OUT_DIR]
#     (defaults: deploy/data/clasp-default.model, out/heads-seeds)
# Env: CLASP_BUILD_DIR (build).
# Needs out/models/default/train and out/heads/unseen (experiments/scripts/train-heads.sh writes
# them). Two seeds train side by side (one thread each): ~7 min each, ~15 min for two on the
# 2-core machine beside other jobs, then ~1 min of evaluation.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
MODEL="${1:-$ROOT/deploy/data/clasp-default.model}"
OUT="${2:-$ROOT/out/heads-seeds}"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
DATA="$ROOT/out/heads"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set: experiments/scripts/train-heads.sh
SEEDS="1 2 3"
source "$ROOT/experiments/scripts/build-tools.sh"
source "$ROOT/experiments/scripts/stats.sh"
heads_tools "$BUILD"  # up to date before the seeds' own (then no-op) builds run side by side
mkdir -p "$OUT"
[[ -f "$TRAIN/episodes.bin" && -f "$DATA/unseen/episodes.bin" ]] ||
  { echo "heads-seeds.sh: run experiments/scripts/train-heads.sh first (it generates $TRAIN and $DATA/unseen)" >&2; exit 1; }

train_seed() { CLASP_BUILD_DIR="$BUILD" bash "$ROOT/experiments/scripts/heads-seed.sh" full "$MODEL" "$1" "$OUT/s$1.model"; }
pending=()
for s in $SEEDS; do
  if [[ ! -f "$OUT/s$s.model" ]]; then
    train_seed "$s" &
    pending+=($!)
    # at most two trainings at a time (2 cores)
    if (( ${#pending[@]} == 2 )); then wait "${pending[0]}"; pending=("${pending[@]:1}"); fi
  fi
done
for p in "${pending[@]}"; do wait "$p"; done

for s in $SEEDS; do
  m="$OUT/s$s.model"
  "$EVAL" caption --model "$m" --data "$DATA/unseen" --beam 5 --json 2>/dev/null > "$OUT/s$s.caption.json"
  "$EVAL" caption --model "$m" --data "$DATA/unseen" --beam 5 --decoded --json 2>/dev/null > "$OUT/s$s.decoded.json"
  "$EVAL" caption --model "$m" --data "$DATA/unseen" --retrieve --json 2>/dev/null > "$OUT/s$s.retrieve.json"
  for e in 1 2 3; do
    for mode in text prior; do
      "$EVAL" generate --model "$m" --episodes 300 --seed "$e" --mode "$mode" --horizon 25 --json \
        2>/dev/null > "$OUT/s$s.h25-$mode.e$e.json"
    done
  done
done

# "seed figures | mean ± sd" of a jq path over the training seeds (each figure in percent; for
# generation, first averaged over the three evaluation seeds)
stat() {  # file-pattern-with-SEED jq-path
  local vals=()
  for s in $SEEDS; do
    local f="${1//SEED/$s}"
    vals+=("$(jq -s "[.[] | $2] | add / length * 100" $f)")
  done
  echo "$(printf '%s\n' "${vals[@]}" | jq -s -r 'map(. * 10 | round / 10) | join(" / ")')" \
       "| $(printf '%s\n' "${vals[@]}" | mean_sd)"
}
echo "== heads training seeds $SEEDS on $(basename "$MODEL"): cell | per seed | mean ± sd"
echo "Table II exact, daemon order (re-ranked) | $(stat "$OUT/sSEED.caption.json" .accuracy)"
echo "Table II exact, beam's own best | $(stat "$OUT/sSEED.decoded.json" .accuracy)"
echo "Table II well-formed, daemon order | $(stat "$OUT/sSEED.caption.json" .well_formed)"
echo "Table II describes the behaviour, daemon order | $(stat "$OUT/sSEED.caption.json" .describes)"
echo "Table II exact on held-out label combinations, daemon order | $(stat "$OUT/sSEED.caption.json" .by_subgroup.held_out_label.accuracy)"
echo "Table II exact, retrieval (no decoder) | $(stat "$OUT/sSEED.retrieve.json" .accuracy)"
echo "Table III useful, text-conditioned, 25 steps | $(stat "$OUT/sSEED.h25-text.e*.json" .useful_rate)"
echo "Table III useful, prior, 25 steps | $(stat "$OUT/sSEED.h25-prior.e*.json" .useful_rate)"
echo "Table III text success at the end, 25 steps | $(stat "$OUT/sSEED.h25-text.e*.json" .final_success_rate)"
