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
