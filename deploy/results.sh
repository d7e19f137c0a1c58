#!/usr/bin/env bash
# One command for the headline of every table of docs/results.md: Table I (retrieval), Table II
# (captions) and Table III (generation), each cell against the paper's figure, written to
# docs/tables.md, with the contact sheets in docs/images/. Every model comes from the shipped
# configs and seeds; one that is missing is first trained by its own script (hours on the 2-core
# machine: deploy/train-default.sh, train-seq2seq.sh and train-joint.sh for three seeds each,
# joint-heads.sh, heads-seeds.sh); once they all exist the evaluation takes 2-4 min alone.
#   bash deploy/results.sh [OUT_DIR] [DOC]   (defaults: out/results, docs/tables.md)
# Rows (docs/results.md says how each recipe was chosen):
#   Table I    gallery 15 x 200, ip, strict, on the unseen split (300 episodes, seed 2002): the
#              shipped distributional encoder and the deterministic one (each its config's seed),
#              and the jointly trained model over its training seeds 1-3;
#   Table II   deploy/table2.sh: four rows x three training seeds, beam 64;
#   Table III  25 steps (the paper-comparable horizon), 300 unseen layouts x evaluation seeds 1-3:
#              random exploration, the scripted demonstrator, and text-conditioned generation and
#              the prior of the shipped heads (training seeds 1-3 on the frozen shipped encoder:
#              deploy/heads-seeds.sh) and of the jointly trained model (its captioner and policy
#              from the paper's total loss, its prior and done head by deploy/joint-heads.sh).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:-$ROOT/out/results}"
DOC="${2:-$ROOT/docs/tables.md}"
CAPTION_BUILD="$ROOT/build-caption"
MODELS_BUILD="$ROOT/build-models"
SHIPPED="$ROOT/deploy/data/clasp-default.model"
DET="$ROOT/out/models/default/clasp-deterministic.model"
UNSEEN="$ROOT/out/heads/unseen"
SEEDS="1 2 3"
source "$ROOT/deploy/build-tools.sh"
source "$ROOT/deploy/stats.sh"
aux_tools "$CAPTION_BUILD"
build_tools "$MODELS_BUILD" OFF clasp-eval
EVAL="$MODELS_BUILD/models/clasp-eval"
mkdir -p "$OUT"

source "$ROOT/deploy/rows.sh"

# 1. Models: whatever is missing, by its own script.
[[ -f "$SHIPPED" ]] || { echo "results.sh: $SHIPPED missing (it is in git)" >&2; exit 1; }
[[ -f "$DET" ]] || bash "$ROOT/deploy/train-default.sh"
[[ -f "$ROOT/out/models/default/train/episodes.bin" && -f "$UNSEEN/episodes.bin" ]] ||
  bash "$ROOT/deploy/train-heads.sh" "$CAPTION_BUILD"
for s in $SEEDS; do
  [[ -f "$(seq2seq_model "$s")" ]] || (cd "$ROOT" && eval "$(seq2seq_train_command "$s")")
  [[ -f "$(joint_model "$s")" ]] || (cd "$ROOT" && eval "$(joint_train_command "$s")")
  # A .full.model without the .heads.json beside it predates session 18's prior budget.
  full="$(joint_full "$s")"
  [[ -f "$full" && -f "${full%.full.model}.heads.json" ]] ||
    bash "$ROOT/deploy/joint-heads.sh" "$(joint_model "$s")" "$CAPTION_BUILD"
done
# heads-seeds.sh evaluates OUT_DIR/s<seed>.model for seeds 1-3, training only the missing ones:
# the shipped file is heads seed 1; the joint set is complete.
mkdir -p "$OUT/heads-seeds" "$OUT/joint-seeds"
ln -sf "$SHIPPED" "$OUT/heads-seeds/s1.model"
for s in $SEEDS; do ln -sf "$(joint_full "$s")" "$OUT/joint-seeds/s$s.model"; done

# 2. Table I.
table1_json() {  # model name: OUT/table1.<name>.json
  "$EVAL" retrieval --model "$1" --data "$UNSEEN" --gallery 15 --galleries 200 --score ip \
    --seed 1 --json 2>/dev/null > "$OUT/table1.$2.json"
}
table1_json "$SHIPPED" shipped
table1_json "$DET" det
for s in $SEEDS; do table1_json "$(joint_model "$s")" "joint.s$s"; done
# 3. Table II.
bash "$ROOT/deploy/table2.sh" "$OUT/table2" "$CAPTION_BUILD" > "$OUT/table2.md"
# 4. Table III: the two learned rows per training seed, random and demonstrator once.
bash "$ROOT/deploy/heads-seeds.sh" "$SHIPPED" "$OUT/heads-seeds" "$CAPTION_BUILD" > "$OUT/heads-seeds.txt"
bash "$ROOT/deploy/heads-seeds.sh" "$SHIPPED" "$OUT/joint-seeds" "$CAPTION_BUILD" > "$OUT/joint-seeds.txt"
for e in 1 2 3; do
  for mode in random demonstrator; do
    "$AUX" generate --mode "$mode" --episodes 300 --seed "$e" --horizon 25 --json 2>/dev/null \
      > "$OUT/h25-$mode.e$e.json"
  done
done
# 5. Contact sheets (docs/results.md, "Contact sheets"), from the root: the caption sheet's title
# names the model and data paths as given.
(cd "$ROOT" && "$AUX" caption --model deploy/data/clasp-default.model --data out/heads/unseen \
  --beam 64 --sheet docs/images/captions-unseen.png --json > "$OUT/sheet-captions.json" 2>/dev/null)
(cd "$ROOT" && "$AUX" generate --model deploy/data/clasp-default.model --mode text --episodes 300 \
  --seed 1 --horizon 25 --sheet docs/images/generated-text.png --json > "$OUT/sheet-text.json" 2>/dev/null)

# "a / b / c (mean ± sd)" of a jq path over files (clasp-eval retrieval's R@k are percentages
# already); one file: its figure.
cells() {  # jq-path files...
  local path="$1" vals=()
  shift
  for f in "$@"; do vals+=("$(jq "$path" "$f")"); done
  if (( ${#vals[@]} == 1 )); then printf '%.1f' "${vals[0]}"; return; fi
  echo "$(printf '%.1f\n' "${vals[@]}" | paste -sd/ | sed 's|/| / |g') ($(printf '%s\n' "${vals[@]}" | mean_sd))"
}
table1_row() {  # name paper files...
  local name="$1" paper="$2"
  shift 2
  echo "| $name | $(cells '.text_to_behaviour.strict["R@1"]' "$@") | $(cells '.text_to_behaviour.strict["R@5"]' "$@")" \
       "| $(cells '.behaviour_to_text.strict["R@1"]' "$@") | $(cells '.behaviour_to_text.strict["R@5"]' "$@") | $paper |"
}
# heads-seeds.sh's line for a cell: "per seed | mean ± sd"
seeds_line() { grep -F "$2 |" "$1" | head -n 1 | cut -d'|' -f2- | sed 's/^ *//; s/ | / (/; s/$/)/'; }
eval_seeds() { jq "$2 * 100" "$OUT"/h25-"$1".e*.json | mean_sd; }

{
  echo "# Tables I-III, regenerated"
  echo
  echo "Written by \`bash deploy/results.sh\` on $(date -u +%Y-%m-%d) at commit" \
       "$(git -C "$ROOT" rev-parse --short HEAD); do not edit by hand. Unseen split: 300 episodes," \
       "seed 2002 (held-out label combinations and words). How each recipe was chosen, every run" \
       "before it and what the cells mean: [results.md](results.md). Cells are training seeds" \
       "1 / 2 / 3 (mean ± sample sd) where a row has three; one figure where it is one model."
  echo
  echo "## Table I: zero-shot retrieval (gallery 15 x 200, ip, strict)"
  echo
  echo "| model | text R@1 | text R@5 | behaviour R@1 | behaviour R@5 | paper (text R@1 / R@5, behaviour R@1 / R@5) |"
  echo "|---|---|---|---|---|---|"
  table1_row "distributional, shipped (alignment only, training seed 1)" "73.3 / 93.3, 66.7 / 100" "$OUT/table1.shipped.json"
  table1_row "deterministic (alignment only, training seed 1)" "40.0 / 73.3, 86.7 / 100" "$OUT/table1.det.json"
  table1_row "distributional, joint (the paper's total loss; near-miss negatives after 6 of 18 epochs)" "73.3 / 93.3, 66.7 / 100" \
    "$OUT"/table1.joint.s{1,2,3}.json
  echo
  echo "## Table II: caption accuracy (beam 64)"
  echo
  grep '^|' "$OUT/table2.md"
  echo
  grep -E '^(unseen|fresh):' "$OUT/table2.md"
  echo
  echo "## Table III: useful trajectories, 25 steps (300 unseen layouts x evaluation seeds 1-3)"
  echo
  echo "A trajectory is useful when a block moved at least 3 cm and none left the board. Learned rows:"
  echo "training seeds 1 / 2 / 3, each the mean over the evaluation seeds."
  echo
  echo "| mode | useful | paper | commanded task achieved at the end |"
  echo "|---|---|---|---|"
  echo "| random exploration | $(eval_seeds random .useful_rate) | 27.7 | $(eval_seeds random .final_success_rate) |"
  for row in heads-seeds:"shipped heads" joint-seeds:"joint"; do
    f="$OUT/${row%%:*}.txt"
    echo "| text-conditioned, ${row#*:} | $(seeds_line "$f" "Table III useful, text-conditioned, 25 steps") | 60.0" \
         "| $(seeds_line "$f" "Table III text success at the end, 25 steps") |"
    echo "| behaviour prior, ${row#*:} | $(seeds_line "$f" "Table III useful, prior, 25 steps") | 87.7 | |"
  done
  echo "| scripted demonstrator (the ceiling) | $(eval_seeds demonstrator .useful_rate) | | $(eval_seeds demonstrator .final_success_rate) |"
  echo
  echo "## Contact sheets"
  echo
  echo "![captions of unseen behaviours](images/captions-unseen.png)"
  echo
  echo "![text-conditioned generation](images/generated-text.png)"
} > "$DOC"
echo "wrote $DOC"
