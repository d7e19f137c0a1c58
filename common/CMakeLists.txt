add_library(clasp_common STATIC error.cpp checksum.cpp binary_io.cpp progress.cpp text.cpp json_config.cpp heap.cpp)
target_link_libraries(clasp_common PUBLIC Threads::Threads nlohmann_json::nlohmann_json)
