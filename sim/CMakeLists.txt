add_library(clasp_sim STATIC board.cpp state.cpp episode.cpp world.cpp tasks.cpp instructions.cpp
            split.cpp planner.cpp demonstrator.cpp episode_io.cpp generate.cpp)
target_link_libraries(clasp_sim PUBLIC clasp_common box2d::box2d Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json)
# Renderer, frame encoder and media writers live in sim/render (library clasp_render).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
