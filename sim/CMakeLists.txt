add_library(clasp_sim STATIC board.cpp state.cpp)
target_link_libraries(clasp_sim PUBLIC clasp_common)
