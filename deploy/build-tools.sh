# Sourced by the training scripts: configures BUILD once (models' modules; AUX = ON|OFF for the
# captioning heads) and brings the named tool targets up to date, so a script never runs a tool
# built from older sources.
#   build_tools BUILD AUX TARGET...
build_tools() {
  local build="$1" aux="$2"
  shift 2
  [[ -f "$build/CMakeCache.txt" ]] ||
    cmake -S "$ROOT" -B "$build" -DCLASP_MODULES="common;sim;models" -DCLASP_MODELS_AUX="$aux"
  cmake --build "$build" -j2 --target "$@"
}
# The captioning tools: builds clasp-sim and clasp-eval-aux in BUILD, sets SIM and AUX to them and
# keeps OpenMP to one thread, so that a training run is bit-reproducible.
#   aux_tools BUILD
aux_tools() {
  SIM="$1/sim/clasp-sim"
  AUX="$1/models/caption/clasp-eval-aux"
  build_tools "$1" ON clasp-sim clasp-eval-aux
  export OMP_NUM_THREADS=1
}
