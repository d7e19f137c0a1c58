add_library(clasp_sim STATIC board.cpp state.cpp)
target_link_libraries(clasp_sim PUBLIC clasp_common)
# Renderer, frame encoder and media writers live in sim/render (library clasp_render).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
