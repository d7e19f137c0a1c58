# clasp_index: the distribution index (exact, graph, diffusion re-ranking, persistence) and its tool.
add_library(clasp_index STATIC
  aligned_buffer.cpp gaussian.cpp index.cpp row_codec.cpp vector_store.cpp store_index.cpp kernels.cpp scoring.cpp flat_index.cpp hnsw_index.cpp
  factory.cpp index_io.cpp wal.cpp durable_index.cpp diffusion.cpp eval.cpp)
target_link_libraries(clasp_index PUBLIC clasp_common OpenMP::OpenMP_CXX Eigen3::Eigen ${CHOLMOD_LIBRARY})
target_include_directories(clasp_index SYSTEM PUBLIC ${CHOLMOD_INCLUDE_DIR})

# The clasp-index tool: commands as a small library (tested), the binary a thin CLI11 main.
add_library(clasp_index_tools STATIC tools/commands.cpp tools/model_build.cpp)
target_link_libraries(clasp_index_tools PUBLIC clasp_index nlohmann_json::nlohmann_json)
# `build --model M --data DIR` needs the models and sim modules; without them it fails loudly.
if(TARGET clasp_models AND TARGET clasp_sim)
  target_link_libraries(clasp_index_tools PUBLIC clasp_models clasp_sim)
  target_compile_definitions(clasp_index_tools PRIVATE CLASP_INDEX_WITH_MODELS)
endif()
add_executable(clasp-index tools/clasp_index.cpp)
target_link_libraries(clasp-index PRIVATE clasp_index_tools CLI11::CLI11 spdlog::spdlog)
