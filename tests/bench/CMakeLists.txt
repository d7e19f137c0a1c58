# Google Benchmark suites: every *.cmake here defines its own targets and starts with a guard such as
# `if(NOT TARGET clasp_index) return() endif()`, so a partial module build still configures.
# Benchmarks are built with the tests but never run by ctest: run them by hand, e.g.
#   ./build/tests/bench/index_bench --benchmark_min_time=0.2
file(GLOB CLASP_BENCH_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS CLASP_BENCH_CMAKE)
  include(${f})
endforeach()
