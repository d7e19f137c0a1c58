#!/usr/bin/env bash
# R@k of clasp's own embeddings stored as fp32, fp16 and int8 (docs/index.md, "clasp's own
# embeddings in fp32, fp16 and int8"). Needs clasp-index built with the models and sim modules.
#   [SPLITS="unseen train"] tests/bench/index_storage_eval.sh BUILD_DIR MODEL DATA_ROOT OUT_DIR
#   e.g. tests/bench/index_storage_eval.sh build-full deploy/data/clasp-default.model out/models/default /tmp/emb
# For each split (DATA_ROOT/<split>) and storage it builds a snapshot, prints `inspect`, and
# evaluates text -> behaviour retrieval with ip and csd; fp16 / int8 are queried with the fp32
# embeddings.
set -euo pipefail
[[ $# -eq 4 ]] || { sed -n 2,8p "$0"; exit 2; }
tool="$1/index/clasp-index" model="$2" data="$3" out="$4"
[[ -x "$tool" ]] || { echo "no clasp-index at $tool (configure with -DCLASP_MODULES=\"common;sim;models;index\")" >&2; exit 1; }
mkdir -p "$out"
echo "# start $(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)"
for split in ${SPLITS:-unseen train}; do
  for type in Flat Flat,fp16 Flat,int8; do
    snap="$out/$split-${type/,/-}.snap"
    "$tool" build --model "$model" --data "$data/$split" --output "$snap" --type "$type"
    "$tool" inspect --index "$snap"
    for score in ip csd; do
      echo "## $split $type $score"
      OMP_NUM_THREADS=1 "$tool" eval --index "$snap" --stored-queries text --query-index "$out/$split-Flat.snap" \
        --score "$score"
    done
  done
done
echo "# end $(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)"
