add_library(clasp_common STATIC error.cpp checksum.cpp binary_io.cpp progress.cpp text.cpp)
target_link_libraries(clasp_common PUBLIC Threads::Threads)
