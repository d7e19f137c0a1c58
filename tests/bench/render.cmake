# Renderer and frame-encoder benchmarks (never run by ctest):
#   ./build-render/tests/bench/render_bench --benchmark_min_time=1
if(NOT TARGET clasp_render)
  return()
endif()
add_executable(render_bench ${CMAKE_CURRENT_LIST_DIR}/render_bench.cpp)
target_link_libraries(render_bench PRIVATE clasp_render benchmark::benchmark)
