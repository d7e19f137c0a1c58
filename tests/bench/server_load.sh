#!/usr/bin/env bash
# The service load table of docs/service.md: server_load once per daemon configuration (workers
# 1, 2 x reply lanes 1, 8), back to back, each process on its own DDS domain, with the shipped
# model and captioning heads. Bounded: ~1-2 min per configuration; every request has a 30 s timeout.
#   tests/bench/server_load.sh [BUILD_DIR] [BASE_DOMAIN]      (defaults: build, 220; domains BASE..BASE+3 <= 230)
# Extra environment (CLASP_BENCH_N, CLASP_BENCH_INDEX, ...) passes through to server_load.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
BASE=${2:-220}
(( BASE >= 1 && BASE + 3 <= 230 )) || { echo "base domain $BASE: need 1..227 (clasp uses domains 0..230)" >&2; exit 1; }
BIN=$BUILD/tests/bench/server_load
[[ -x $BIN ]] || { echo "no $BIN: configure with -DCLASP_BUILD_BENCHMARKS=ON and build server_load" >&2; exit 1; }
export CLASP_BENCH_MODEL=${CLASP_BENCH_MODEL:-deploy/data/clasp-default.model}
export CLASP_BENCH_CAPTIONER=${CLASP_BENCH_CAPTIONER:-deploy/data/clasp-default.model}
i=0
for workers in 1 2; do
  for lanes in 1 8; do
    echo "== workers $workers, reply lanes $lanes (domain $((BASE + i)), load: $(cut -d' ' -f1-3 /proc/loadavg))"
    CLASP_DDS_DOMAIN=$((BASE + i)) CLASP_BENCH_WORKERS=$workers CLASP_BENCH_LANES=$lanes \
      timeout 600 "$BIN" --benchmark_counters_tabular=false 2>&1 | grep -E '^BM_|Error|error|what\(\)'
    i=$((i + 1))
  done
done
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
