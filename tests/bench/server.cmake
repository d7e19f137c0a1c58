# Service load/latency benchmarks (docs/service.md). Never run by ctest.
if(NOT TARGET clasp_engine_doubles OR NOT TARGET clasp_client)
  return()
endif()
add_executable(server_load ${CMAKE_CURRENT_LIST_DIR}/server_load.cpp)
target_link_libraries(server_load PRIVATE clasp_engine_doubles clasp_client benchmark::benchmark)
