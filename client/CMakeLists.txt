# clasp_client: typed calls over DDS with timeouts and reply matching, plus batch evaluation.
add_library(clasp_client STATIC client.cpp eval.cpp)
target_link_libraries(clasp_client PUBLIC clasp_wire clasp_common nlohmann_json::nlohmann_json Threads::Threads)

# The CLI's subcommands, over simulator datasets (clasp_sim) when that module is built.
if(TARGET clasp_sim)
  add_library(clasp_cli STATIC commands.cpp dataset.cpp)
  target_link_libraries(clasp_cli PUBLIC clasp_client clasp_sim)
  add_executable(clasp main.cpp)
  target_link_libraries(clasp PRIVATE clasp_cli CLI11::CLI11)
endif()
