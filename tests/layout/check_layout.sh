#!/usr/bin/env bash
# The house rules that keep clasp readable, checked over every tracked source file outside tests/:
#   - no source file over 600 lines, no function over 80 (universal-ctags finds the functions);
#   - no history in code, scripts or docs ("session N" belongs in docs/notebook.md and git log);
#   - no absolute machine paths.
# Prints each breach and exits 1 if there is one.
#   bash tests/layout/check_layout.sh [REPO_ROOT]
set -uo pipefail
root=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
cd "$root"
max_file=600 max_function=80
failed=0
breach() { echo "$1"; failed=1; }

mapfile -t sources < <(git ls-files -co --exclude-standard -- '*.cpp' '*.h' | grep -v '^tests/' | grep -v '^build')
for f in "${sources[@]}"; do
  [[ -f $f ]] || continue
  n=$(wc -l < "$f")
  (( n > max_file )) && breach "$f: $n lines (at most $max_file)"
done

command -v ctags >/dev/null || { echo "universal-ctags is not installed (deploy/install-deps.sh)"; exit 1; }
while IFS=$'\t' read -r name file start end; do
  (( end - start + 1 > max_function )) && breach "$file:$start: $name is $((end - start + 1)) lines (at most $max_function)"
done < <(ctags --c++-kinds=f --fields=+ne --extras=-q -f - "${sources[@]}" |
         awk -F'\t' '{ s = ""; e = ""; for (i = 4; i <= NF; i++) { if ($i ~ /^line:/) s = substr($i, 6); if ($i ~ /^end:/) e = substr($i, 5) }
                       if (s != "" && e != "") print $1 "\t" $2 "\t" s "\t" e }')

while IFS= read -r hit; do breach "history outside docs/notebook.md: $hit"; done < <(
  git grep -niE "session [0-9]+" -- . ':!docs/notebook.md' ':!tests/layout/check_layout.sh')
while IFS= read -r hit; do breach "absolute machine path: $hit"; done < <(
  git grep -nE "/(work|root|home/[a-z]+)/" -- . ':!tests/layout/check_layout.sh')

exit $failed
