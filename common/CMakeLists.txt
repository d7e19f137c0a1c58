add_library(clasp_common STATIC error.cpp checksum.cpp binary_io.cpp progress.cpp text.cpp json_config.cpp heap.cpp)
target_link_libraries(clasp_common PUBLIC Threads::Threads nlohmann_json::nlohmann_json)
# The command-line frame of every clasp tool (common/cli_app.h).
add_library(clasp_cli_app STATIC cli_app.cpp)
target_link_libraries(clasp_cli_app PUBLIC clasp_common CLI11::CLI11 spdlog::spdlog)
