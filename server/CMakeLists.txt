# clasp_server: the service core (plain structs, no DDS), the DDS layer, config and daemon life
# cycle; clasp-server is a thin main over it.
add_library(clasp_server STATIC
  validate.cpp service.cpp standin.cpp engines.cpp config.cpp dds_server.cpp daemon.cpp)
target_link_libraries(clasp_server PUBLIC clasp_wire clasp_common nlohmann_json::nlohmann_json spdlog::spdlog
                                          Threads::Threads)
# The real index (DurableIndex: snapshot + write-ahead log) when index/ is built.
if(TARGET clasp_index)
  target_sources(clasp_server PRIVATE index_store.cpp)
  target_link_libraries(clasp_server PUBLIC clasp_index)
  target_compile_definitions(clasp_server PUBLIC CLASP_HAVE_INDEX=1)
endif()
# The real model (models/ClaspModel), and the frame encoder for frame-based ingest when built.
if(TARGET clasp_models AND EXISTS ${CMAKE_SOURCE_DIR}/models/clasp_model.h)
  target_sources(clasp_server PRIVATE clasp_model_adapter.cpp)
  target_link_libraries(clasp_server PUBLIC clasp_models)
  target_compile_definitions(clasp_server PUBLIC CLASP_HAVE_MODELS=1)
  # The captioning heads (models/caption's AuxHeads + beam search) when models/caption is built.
  if(TARGET clasp_heads)
    target_link_libraries(clasp_server PUBLIC clasp_heads)
    target_compile_definitions(clasp_server PRIVATE CLASP_HAVE_CAPTION=1)
  endif()
  if(TARGET clasp_render)
    target_link_libraries(clasp_server PUBLIC clasp_render)
    target_compile_definitions(clasp_server PRIVATE CLASP_HAVE_RENDER=1)
  endif()
endif()

add_executable(clasp-server main.cpp)
target_link_libraries(clasp-server PRIVATE clasp_server CLI11::CLI11)
