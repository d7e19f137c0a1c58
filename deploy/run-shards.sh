#!/usr/bin/env bash
# Several clasp daemons on one machine, each serving one shard of the index, in one DDS domain on
# loopback; the client scatters each query to all of them and merges the top-k.
#   deploy/run-shards.sh [SHARDS=3] [DATASET_DIR]
# Env: CLASP_BUILD_DIR (default build), CLASP_DDS_DOMAIN (default 42), CLASP_MODEL (default: the
# shipped model), CLASP_SHARD_DIR (default out/shards).
set -euo pipefail
cd "$(dirname "$0")/.."
SHARDS=${1:-3}
DATASET=${2:-}
BUILD=${CLASP_BUILD_DIR:-build}
export CLASP_DDS_DOMAIN=${CLASP_DDS_DOMAIN:-42}
DIR=${CLASP_SHARD_DIR:-out/shards}
MODEL=${CLASP_MODEL:-deploy/data/clasp-default.model}
[[ -f "$MODEL" ]] || { echo "run-shards.sh: model file $MODEL does not exist" >&2; exit 1; }
SERVER="$BUILD/server/clasp-server"
CLI="$BUILD/client/clasp"
mkdir -p "$DIR"
fastdds shm clean >/dev/null 2>&1 || true
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait || true
  fastdds shm clean >/dev/null 2>&1 || true
}
trap cleanup EXIT
for ((s = 0; s < SHARDS; s++)); do
  "$SERVER" --config deploy/clasp.json --model "$MODEL" --server-id "shard$s" --shard "$s" --num-shards "$SHARDS" \
    --index-dir "$DIR/shard$s" --log-level warn > "$DIR/shard$s.out" 2> "$DIR/shard$s.log" &
  pids+=($!)
done
for ((s = 0; s < SHARDS; s++)); do
  for _ in $(seq 100); do grep -q "clasp-server ready" "$DIR/shard$s.out" 2>/dev/null && break; sleep 0.1; done
done
"$CLI" status
if [[ -n "$DATASET" ]]; then "$CLI" ingest "$DATASET"; fi
"$CLI" query "push the red moon to the top left corner" -k 5
"$CLI" status
