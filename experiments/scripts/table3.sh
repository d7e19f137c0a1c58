#!/usr/bin/env bash
# Table III of docs/notebook.md (B) on a model file with heads: useful trajectories, task success,
# blocks pushed off and nothing moved for random exploration, text-conditioned generation, the
# behaviour prior and the scripted demonstrator, every row at ONE horizon per table (25 steps, the
# paper-comparable one, and 100), 300 unseen layouts per evaluation seed (1-3; text and prior also
# 11-13, layouts no generation setting was chosen on), plus the diagnostic rows (one prior draw,
# no stop, the task's predicate as the stop). At 100 steps the prior's own step budget
# (prior.horizon) is turned off so that every row of that table runs the same horizon.
#   bash experiments/scripts/table3.sh [MODEL] [OUT_DIR]
#     (defaults: deploy/data/clasp-default.model, out/table3)
# Env: CLASP_BUILD_DIR (build).
# Writes OUT_DIR/<cell>.s<seed>.json (clasp-eval generate --json) and prints, per cell, the
# mean and sample sd over the seeds in percent, and per family the success rates of the text rows
# and of the demonstrator (the ceiling). One thread; ~3 min on the shared 2-core machine.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
MODEL="${1:-$ROOT/deploy/data/clasp-default.model}"
OUT="${2:-$ROOT/out/table3}"
BUILD="${CLASP_BUILD_DIR:-$ROOT/build}"
EVAL="$BUILD/experiments/clasp-eval"
source "$ROOT/experiments/scripts/build-tools.sh"
source "$ROOT/experiments/scripts/stats.sh"
build_tools "$BUILD" clasp-eval
export OMP_NUM_THREADS=1
mkdir -p "$OUT"

run() {  # cell seeds args...
  local cell="$1" seeds="$2"
  shift 2
  for s in $seeds; do
    "$EVAL" generate --model "$MODEL" --episodes 300 --seed "$s" --json "$@" > "$OUT/$cell.s$s.json"
  done
}
# mean ± sd (percent) of a JSON field over the cell's files for the given seeds
stat() {  # cell seeds jq-path
  local files=()
  for s in $2; do files+=("$OUT/$1.s$s.json"); done
  jq "$3 * 100" "${files[@]}" | mean_sd
}

for H in 25 100; do
  PRIOR_H=()
  [[ $H == 100 ]] && PRIOR_H=(--prior-horizon 0)
  run "h$H-random" "1 2 3" --mode random --horizon "$H"
  run "h$H-text" "1 2 3 11 12 13" --mode text --horizon "$H"
  run "h$H-prior" "1 2 3 11 12 13" --mode prior --horizon "$H" "${PRIOR_H[@]}"
  run "h$H-demonstrator" "1 2 3" --mode demonstrator --horizon "$H"
  run "h$H-prior-one-draw" "1 2 3" --mode prior --horizon "$H" "${PRIOR_H[@]}" --resample 1
  run "h$H-text-no-stop" "1 2 3" --mode text --horizon "$H" --stop none
  run "h$H-text-oracle-stop" "1 2 3" --mode text --horizon "$H" --stop oracle
  echo "== horizon $H: cell | useful | useful seeds 11-13 | success | at the end | pushed off | nothing moved"
  for cell in random text prior demonstrator prior-one-draw text-no-stop text-oracle-stop; do
    held="-"
    [[ $cell == text || $cell == prior ]] && held="$(stat "h$H-$cell" "11 12 13" .useful_rate)"
    echo "$cell | $(stat "h$H-$cell" "1 2 3" .useful_rate) | $held | $(stat "h$H-$cell" "1 2 3" .success_rate)" \
         "| $(stat "h$H-$cell" "1 2 3" .final_success_rate) | $(stat "h$H-$cell" "1 2 3" .pushed_off_rate)" \
         "| $(stat "h$H-$cell" "1 2 3" .still_rate)"
  done
  echo "== horizon $H, success by family (some step / at the end)"
  for fam in block2absolutelocation block2block block2block_relative_location block2relativelocation separate_blocks; do
    echo "$fam | text $(stat "h$H-text" "1 2 3" ".by_family.$fam.success_rate") /" \
         "$(stat "h$H-text" "1 2 3" ".by_family.$fam.final_success_rate")" \
         "| demonstrator $(stat "h$H-demonstrator" "1 2 3" ".by_family.$fam.success_rate")" \
         "| random $(stat "h$H-random" "1 2 3" ".by_family.$fam.success_rate")"
  done
done
