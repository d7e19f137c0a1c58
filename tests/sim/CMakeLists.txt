clasp_test(sim_board_test SOURCES board_test.cpp LIBS clasp_sim)
clasp_test(sim_demonstrator_test SOURCES demonstrator_test.cpp LIBS clasp_sim LABEL slow)
# Renderer and frame-encoder tests (tests/sim/render mirrors sim/render).
if(TARGET clasp_render AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
