# Models benchmarks: training-step FLOP rate of the CLASP objective, and the GEMM it rests on.
if(NOT TARGET clasp_models)
  return()
endif()
add_executable(models_bench ${CMAKE_CURRENT_LIST_DIR}/models_bench.cpp)
target_link_libraries(models_bench PRIVATE clasp_models benchmark::benchmark)
