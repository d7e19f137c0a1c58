#!/usr/bin/env bash
# Table II of docs/results.md (B): caption accuracy of the distributional, deterministic and Seq2Seq
# rows, three training seeds each, on two sets of behaviours that no model was trained on:
#   - unseen: the project's unseen split (300 episodes, seed 2002): 190 held-out label
#     combinations and 110 seen labels in held-out words (docs/simulator.md, "Held-out ...");
#   - fresh: 300 new episodes of the train split (seed 7007): new layouts and behaviours of the
#     training tasks, the paper's setting (its "unseen" behaviours come from a held-out
#     Language-Table dataset of the same tasks).
# Per cell: the exact label (the caption parses to the episode's label) and "describes the
# behaviour" (sim::label_describes: the caption's command, posed at the first state, is achieved at
# the last). The CLASP rows caption in the daemon's order (the beam re-ranked in the aligned space,
# instructions first); Seq2Seq has no text side to re-rank against, so the beam's best.
# Rows:
#   distributional: the shipped file (its heads are seed 1) and caption-only heads of seeds 2, 3 on
#     its frozen encoder;
#   deterministic: caption-only heads of seeds 1-3 on out/models/default/clasp-deterministic.model
#     (deploy/train-default.sh);
#   Seq2Seq: out/seq2seq/seq2seq160k-e36[-sN].model (bash deploy/train-seq2seq.sh BUILD N
#     encoder36, 40-60 min per seed alone, 80 with three side by side; since session 18, 36
#     epochs: 12 until session 15, 24 in sessions 16-17; the script stops if one is missing);
#   joint (since session 16): CLASP and its captioner and policy trained together by the paper's
#     total loss, captioning with its own jointly trained mapper in the daemon's order; since
#     session 17 out/joint/joint160k-cur18[-sN].model: 6 plain epochs, then 12 with the
#     distributional recipe's near-miss negatives (bash deploy/train-joint.sh BUILD N, 35-45 min
#     per seed; session 16: out/joint/joint160k-neg[-sN].model, 12 epochs with the negatives).
# Caption-only heads are deploy/configs/aux-default.json with the generator, prior and done head off;
# their LM and mapper train exactly as in the full heads (the other heads draw from streams of
# their own). Missing ones are trained, two at a time (~3.5 min each, 1.3 of it loading the 160k
# episodes).
# Beam width 64 since session 16: of 5 / 10 / 20 / 32 / 40 / 64 on the validation split (unseen,
# 600 episodes, seed 5005), the widest gave the CLASP rows their best exact label on every heads
# seed and left Seq2Seq's unchanged (docs/captioning.md, "Session 16"); beam 5 is sessions 5-15's.
#   bash deploy/table2.sh [OUT_DIR] [BUILD_DIR] [BEAM]   (defaults: out/table2, build-caption, 64)
# Needs out/models/default/train and out/heads/unseen (deploy/train-heads.sh writes them).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:-$ROOT/out/table2}"
BUILD="${2:-$ROOT/build-caption}"
BEAM="${3:-64}"
AUX="$BUILD/models/caption/clasp-eval-aux"
SIM="$BUILD/sim/clasp-sim"
DATA="$ROOT/out/heads"
TRAIN="$ROOT/out/models/default/train"  # the heads' training set: deploy/train-heads.sh
DIST="$ROOT/deploy/data/clasp-default.model"
DET="$ROOT/out/models/default/clasp-deterministic.model"
SEEDS="1 2 3"
source "$ROOT/deploy/build-tools.sh"
source "$ROOT/deploy/stats.sh"
build_tools "$BUILD" ON clasp-sim clasp-eval-aux
export OMP_NUM_THREADS=1
mkdir -p "$OUT"
[[ -f "$TRAIN/episodes.bin" && -f "$DATA/unseen/episodes.bin" ]] ||
  { echo "table2.sh: run deploy/train-heads.sh first (it generates $TRAIN and $DATA/unseen)" >&2; exit 1; }
[[ -f "$DET" ]] || { echo "table2.sh: $DET missing (deploy/train-default.sh trains it)" >&2; exit 1; }
source "$ROOT/deploy/rows.sh"
for s in $SEEDS; do
  [[ -f "$(seq2seq_model "$s")" ]] ||
    { echo "table2.sh: $(seq2seq_model "$s") missing: $(seq2seq_train_command "$s")" >&2; exit 1; }
  [[ -f "$(joint_model "$s")" ]] ||
    { echo "table2.sh: $(joint_model "$s") missing: $(joint_train_command "$s")" >&2; exit 1; }
done
[[ -f "$DATA/fresh/episodes.bin" ]] ||
  "$SIM" generate --split train --episodes 300 --seed 7007 --out "$DATA/fresh" --threads 2

jq 'del(.prior.stop_threshold, .prior.stop_patience, .done) | .train.beta_policy = 0 |
    .train.prior_steps = 0 | .train.done_steps = 0' "$ROOT/deploy/configs/aux-default.json" \
  > "$OUT/caption-only.json"
pending=()
heads() {  # name encoder seed: caption-only heads OUT/<name>-s<seed>.aux
  local aux="$OUT/$1-s$3.aux"
  [[ -f "$aux" ]] && return 0
  "$AUX" train --model "$2" --data "$TRAIN" --out "$aux.tmp" --config "$OUT/caption-only.json" \
    --seed "$3" 2> "$OUT/$1-s$3.train.log" && mv "$aux.tmp" "$aux" &
  pending+=($!)
  if (( ${#pending[@]} == 2 )); then wait "${pending[0]}"; pending=("${pending[@]:1}"); fi
}
heads dist "$DIST" 2
heads dist "$DIST" 3
for s in $SEEDS; do heads det "$DET" "$s"; done
for p in "${pending[@]}"; do wait "$p"; done

for set in unseen fresh; do
  for s in $SEEDS; do
    if [[ "$s" == 1 ]]; then dist_heads=(); else dist_heads=(--aux "$OUT/dist-s$s.aux"); fi
    "$AUX" caption --model "$DIST" "${dist_heads[@]}" --data "$DATA/$set" --beam "$BEAM" \
      --well-formed-first 1 --json 2>/dev/null > "$OUT/dist.$set.s$s.json"
    "$AUX" caption --model "$DET" --aux "$OUT/det-s$s.aux" --data "$DATA/$set" --beam "$BEAM" \
      --well-formed-first 1 --json 2>/dev/null > "$OUT/det.$set.s$s.json"
    "$AUX" caption --model "$(seq2seq_model "$s")" --data "$DATA/$set" --beam "$BEAM" --decoded --json \
      2>/dev/null > "$OUT/seq2seq.$set.s$s.json"
    "$AUX" caption --model "$(joint_model "$s")" --data "$DATA/$set" --beam "$BEAM" --json \
      2>/dev/null > "$OUT/joint.$set.s$s.json"
  done
done

cell() {  # row set jq-path: "s1 / s2 / s3 (mean ± sd)" in percent, one decimal
  local vals=()
  for s in $SEEDS; do vals+=("$(jq "$3 * 100" "$OUT/$1.$2.s$s.json")"); done
  echo "$(printf '%.1f\n' "${vals[@]}" | paste -sd/ | sed 's|/| / |g') ($(printf '%s\n' "${vals[@]}" | mean_sd))"
}
pct() { printf '%.2f' "$(jq "$2 * 100" "$1")"; }  # file jq-path
echo "| Table II (B), beam $BEAM, seeds 1 / 2 / 3 (mean ± sd) | unseen: exact label | unseen: describes" \
     "| unseen, held-out combinations: exact | unseen, seen labels: exact | fresh episodes: exact" \
     "| fresh episodes: describes | paper |"
echo "|---|---|---|---|---|---|---|---|"
for row in dist:distributional:46.6 det:deterministic:40.0 seq2seq:Seq2Seq:26.6 joint:"distributional, joint":46.6; do
  IFS=: read -r key name paper <<< "$row"
  echo "| $name | $(cell "$key" unseen .accuracy) | $(cell "$key" unseen .describes)" \
       "| $(cell "$key" unseen .by_subgroup.held_out_label.accuracy)" \
       "| $(cell "$key" unseen .by_subgroup.seen_label.accuracy) | $(cell "$key" fresh .accuracy)" \
       "| $(cell "$key" fresh .describes) | $paper |"
done
for set in unseen fresh; do
  echo "$set: chance of 'describes' for a uniformly random label $(pct "$OUT/dist.$set.s1.json" .chance_describes) %;" \
       "exact label of a captioner that always describes the behaviour, naming one of the labels" \
       "that do at random, $(pct "$OUT/dist.$set.s1.json" .uniform_describer_exact) %"
done
