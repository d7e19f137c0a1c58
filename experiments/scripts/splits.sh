# Sourced by the reproduction scripts: the project's fixed dataset splits, generated once (episode i
# depends only on (seed, i)) and checked, so a script never trains on a stale or partial set.
#   train_split SIM DIR    the training set of the encoders AND the heads: train split, 160000
#                          episodes, seed 1001 (~2.5 min on 2 threads)
#   unseen_split SIM DIR   the test set: unseen split, 300 episodes, seed 2002
#   fresh_split SIM DIR    Table II's fresh episodes: new layouts and behaviours of the training
#                          tasks (the paper's setting), train split, 300 episodes, seed 7007
train_split() {
  local sim="$1" dir="$2"
  [[ -f "$dir/episodes.bin" ]] ||
    "$sim" generate --split train --episodes 160000 --seed 1001 --out "$dir" --threads 2
  # An older 20k or 80k set left in place would silently change every recipe trained on it.
  local count
  count="$(jq -r .count "$dir/manifest.json")"
  if [[ "$count" != 160000 ]]; then
    echo "$dir holds $count episodes, expected 160000 (remove it to regenerate)" >&2
    return 1
  fi
}
unseen_split() {
  [[ -f "$2/episodes.bin" ]] ||
    "$1" generate --split unseen --episodes 300 --seed 2002 --out "$2" --threads 2
}
fresh_split() {
  [[ -f "$2/episodes.bin" ]] ||
    "$1" generate --split train --episodes 300 --seed 7007 --out "$2" --threads 2
}
