#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install packages, build, simulate a set of
# behaviours (and write one as a clip and a contact sheet), start clasp-server on the shipped
# default model, ingest the behaviours into its index over DDS, then ask it sample queries and a
# caption and print the answers.
#   bash deploy/demo.sh
# Env: CLASP_BUILD_DIR (build), CLASP_DEMO_DIR (out/demo), CLASP_DDS_DOMAIN (a free id 1..230),
#      CLASP_DEMO_EPISODES (300).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
BUILD=${CLASP_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target clasp-server clasp clasp-sim
SIM=$BUILD/sim/clasp-sim
SERVER=$BUILD/server/clasp-server
CLI=$BUILD/client/clasp
MODEL=deploy/data/clasp-default.model
[[ -f $MODEL ]] || { echo "demo: the shipped model $MODEL is missing" >&2; exit 1; }

WORK=${CLASP_DEMO_DIR:-out/demo}
DATA=$WORK/behaviours
EPISODES=${CLASP_DEMO_EPISODES:-300}
export CLASP_DDS_DOMAIN=${CLASP_DDS_DOMAIN:-$((100 + RANDOM % 100))}
mkdir -p "$WORK"

echo "== 1. simulate $EPISODES held-out (unseen) behaviours with rendered frames"
if [[ ! -f $DATA/manifest.json ]]; then
  "$SIM" generate --split unseen --episodes "$EPISODES" --seed 2026 --frames --out "$DATA"
fi
"$SIM" render --data "$DATA" --episode 0 --out "$WORK/episode0"
echo "   wrote $WORK/episode0.mp4 and $WORK/episode0.png"

echo "== 2. start clasp-server (model $MODEL, DDS domain $CLASP_DDS_DOMAIN, loopback only)"
rm -rf "$WORK/index"
"$SERVER" --config deploy/clasp.json --model "$MODEL" --index-dir "$WORK/index" \
  > "$WORK/server.out" 2> "$WORK/server.log" &
SERVER_PID=$!
cleanup() {
  kill -TERM "$SERVER_PID" 2>/dev/null || true
  wait "$SERVER_PID" 2>/dev/null || true
}
trap cleanup EXIT
for _ in $(seq 300); do
  grep -q "clasp-server ready" "$WORK/server.out" 2>/dev/null && break
  kill -0 "$SERVER_PID" 2>/dev/null || { cat "$WORK/server.log" >&2; exit 1; }
  sleep 0.1
done

echo "== 3. ingest the behaviours over DDS (encoded by the behaviour encoder, logged before the ack)"
"$CLI" ingest "$DATA"

echo "== 4. zero-shot text -> behaviour retrieval"
"$CLI" query "push the red moon to the top left corner" -k 5
"$CLI" query "slide the blue cube towards the green star" -k 5

echo "== 5. caption-on-demand for simulated episode 0 (beam 5)"
"$CLI" caption "$DATA:0" --beam 5

echo "== 6. status"
"$CLI" status
