# Sourced by the reproduction scripts: configures the one build folder BUILD once (the default
# modules, Release) and brings the named tool targets up to date, so a script never runs a tool
# built from older sources.
#   build_tools BUILD TARGET...
build_tools() {
  local build="$1"
  shift
  [[ -f "$build/CMakeCache.txt" ]] || cmake -S "$ROOT" -B "$build" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build" -j2 --target "$@"
}
# The heads' tools: builds clasp-sim, clasp-heads and clasp-eval in BUILD, sets SIM, HEADS and
# EVAL to them and keeps OpenMP to one thread, so that a training run is bit-reproducible.
#   heads_tools BUILD
heads_tools() {
  SIM="$1/sim/clasp-sim"
  HEADS="$1/models/heads/clasp-heads"
  EVAL="$1/experiments/clasp-eval"
  build_tools "$1" clasp-sim clasp-heads clasp-eval
  export OMP_NUM_THREADS=1
}
