# Google Benchmark suites, one <module>.cmake per module (each defines its own targets).
# Benchmarks are built with the tests but never run by ctest: run them by hand, e.g.
#   ./build/tests/bench/index_bench --benchmark_min_time=0.2
foreach(module IN LISTS CLASP_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}.cmake)
  endif()
endforeach()
