# Simulator benchmarks: physics steps/s (kinematic vs motor effector), episodes/s with true-state
# features and, when clasp_render exists, with rendering + frame encoding.
#   ./build-sim/tests/bench/sim_bench --benchmark_min_time=0.5
if(NOT TARGET clasp_dataset)
  return()
endif()
add_executable(sim_bench ${CMAKE_CURRENT_LIST_DIR}/sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE clasp_dataset benchmark::benchmark)
