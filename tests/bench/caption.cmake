# Benchmarks of the auxiliary heads: caption decoding (beam / greedy), the caption-loss training
# step, RealNVP sampling and a policy control step.
if(NOT TARGET clasp_experiments)
  return()
endif()
add_executable(caption_bench ${CMAKE_CURRENT_LIST_DIR}/caption_bench.cpp)
target_link_libraries(caption_bench PRIVATE clasp_experiments benchmark::benchmark)
target_compile_definitions(caption_bench PRIVATE CLASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
