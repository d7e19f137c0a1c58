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

add_executable(clasp-server main.cpp)
target_link_libraries(clasp-server PRIVATE clasp_server CLI11::CLI11)
