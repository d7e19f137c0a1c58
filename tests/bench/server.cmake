# Service load/latency benchmarks (docs/service.md). Never run by ctest.
if(NOT TARGET clasp_server OR NOT TARGET clasp_client OR NOT TARGET clasp_index)
  return()
endif()
add_executable(server_load ${CMAKE_CURRENT_LIST_DIR}/server_load.cpp)
target_link_libraries(server_load PRIVATE clasp_server clasp_client benchmark::benchmark)
# The real model's paths (default vs one-thread encode, recomputing vs cached caption decode).
if(TARGET clasp_models)
  target_compile_definitions(server_load PRIVATE CLASP_BENCH_HAVE_MODELS=1)
endif()
if(TARGET clasp_heads)
  target_link_libraries(server_load PRIVATE clasp_heads)
  target_compile_definitions(server_load PRIVATE CLASP_BENCH_HAVE_CAPTION=1)
endif()
