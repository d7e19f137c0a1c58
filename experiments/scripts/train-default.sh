#!/usr/bin/env bash
# Reproduces the shipped CLASP model and the retrieval table (docs/notebook.md, Table I).
#   bash experiments/scripts/train-default.sh
# Env: CLASP_BUILD_DIR (build).
# Steps (all seeds fixed; training runs on 1 thread so the result is bit-reproducible):
#   1. clasp-sim generate: train split, 160000 episodes, seed 1001 (~5-10 min; episode i depends
#      only on (seed, i), so the first 80000 are the previous 80k set); unseen split, 300 episodes,
#      seed 2002
#   2. clasp-train both variants (experiments/configs/clasp-{distributional,deterministic}.json),
#      each at its config's train.seed (1 for both: of training seeds 1-3 the run with the lowest
#      final training loss; docs/models.md), one after the other (~15-25 min each on one core).
#      One recipe for both but the learning rate (AdamW 0.001 distributional, 0.0005
#      deterministic; docs/models.md): all 160000 episodes, batch 128, 12 epochs, behaviour rows
#      strided by 4 plus one input row per block holding its offsets to the other blocks
#      (behaviour.stride, behaviour.block_tokens, behaviour.block_relations), and 2 near-miss text
#      negatives per episode (train.text_negatives: the distributional variant from the start, the
#      deterministic one after 6 plain epochs, train.text_negatives_after; docs/models.md)
#   3. export the distributional model (no optimiser state) to deploy/data/clasp-default.model
#   4. clasp-eval retrieval on unseen: gallery 15 (200 random galleries, seed 1) and the whole split,
#      scores ip and csd; the markdown table goes to out/models/results-table.md
#   5. experiments/scripts/train-heads.sh: the captioner, generator and prior on the new (frozen)
#      encoder, bundled into the same file, so the daemon's one-file default model is whole again
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
OUT="$ROOT/out/models/default"
SIM="$BUILD/sim/clasp-sim"
TRAIN="$BUILD/models/clasp-train"
EVAL="$BUILD/experiments/clasp-eval"
source "$ROOT/experiments/scripts/build-tools.sh"
build_tools "$BUILD" clasp-sim clasp-train clasp-eval clasp-model-export
mkdir -p "$OUT"
source "$ROOT/experiments/scripts/splits.sh"
train_split "$SIM" "$OUT/train"
unseen_split "$SIM" "$OUT/unseen"
for v in distributional deterministic; do
  # A model that finished its configured epochs from the config as it is now is kept (remove
  # out/models/default to retrain); one trained from another config, or with no copy of its
  # config beside it, is retrained. The configs' "comment" does not count.
  config="$ROOT/experiments/configs/clasp-$v.json"
  want="$(jq -r .train.epochs "$config")"
  have="$(tail -n 1 "$OUT/clasp-$v.model.log.jsonl" 2>/dev/null | jq -r .epoch 2>/dev/null || true)"
  [[ -f "$OUT/clasp-$v.model" && "$have" == "$want" ]] &&
    cmp -s <(jq -S 'del(.comment)' "$config") <(jq -S 'del(.comment)' "$OUT/clasp-$v.config.json" 2>/dev/null) &&
    continue
  "$TRAIN" --config "$config" --data "$OUT/train" --val "$OUT/unseen" \
    --out "$OUT/clasp-$v.model" --seed "$(jq -r .train.seed "$config")" --threads 1
  cp "$config" "$OUT/clasp-$v.config.json"
done
mkdir -p "$ROOT/deploy/data"
"$BUILD/models/clasp-model-export" --model "$OUT/clasp-distributional.model" \
  --out "$ROOT/deploy/data/clasp-default.model"

TABLE="$ROOT/out/models/results-table.md"
{
  echo "| variant | score | gallery | text R@1 | text R@5 | text R@10 | beh. R@1 | beh. R@5 | beh. R@10 | text R@1 sem. | beh. R@1 sem. |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for v in distributional deterministic; do
    for score in ip csd; do
      for g in 15 0; do
        "$EVAL" retrieval --model "$OUT/clasp-$v.model" --data "$OUT/unseen" --gallery "$g" \
          --galleries 200 --score "$score" --seed 1 --json |
          jq -r --arg v "$v" '"| \($v) | \(.score) | \(.gallery) | " +
            ([.text_to_behaviour.strict["R@1","R@5","R@10"], .behaviour_to_text.strict["R@1","R@5","R@10"],
              .text_to_behaviour.semantic["R@1"], .behaviour_to_text.semantic["R@1"]]
             | map(. * 10 | round / 10 | tostring) | join(" | ")) + " |"'
      done
    done
  done
} > "$TABLE"
cat "$TABLE"

# The export above wrote a plain encoder file; the daemon serves captions from the same file.
CLASP_BUILD_DIR="$BUILD" bash "$ROOT/experiments/scripts/train-heads.sh"
