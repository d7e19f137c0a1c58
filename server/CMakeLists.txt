# clasp_server: the service core (plain structs, no DDS), the engines it serves (the trained model
# through models/, its captioning heads, the frame encoder of sim/render, the index of index/), the
# DDS layer, config and daemon life cycle; clasp-server is a thin main over it.
set(server_engines clasp_models clasp_heads clasp_render clasp_index)
foreach(dependency IN LISTS server_engines)
  if(NOT TARGET ${dependency})
    message(FATAL_ERROR "server/ needs the target ${dependency}: add its module to CLASP_MODULES "
                        "(\"${CLASP_MODULES}\") or leave server out")
  endif()
endforeach()
add_library(clasp_server STATIC
  validate.cpp service.cpp clasp_model_adapter.cpp index_store.cpp engine_factory.cpp config.cpp dds_server.cpp
  daemon.cpp)
target_link_libraries(clasp_server PUBLIC clasp_wire clasp_common ${server_engines} nlohmann_json::nlohmann_json
                                          spdlog::spdlog Threads::Threads)

add_executable(clasp-server main.cpp)
target_link_libraries(clasp-server PRIVATE clasp_server CLI11::CLI11)
