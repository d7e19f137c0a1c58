add_library(clasp_sim STATIC board.cpp state.cpp episode.cpp world.cpp tasks.cpp instructions.cpp
            split.cpp planner.cpp demonstrator.cpp episode_io.cpp generate.cpp
            describes.cpp)
target_link_libraries(clasp_sim PUBLIC clasp_common box2d::box2d Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json)
# Renderer, frame encoder and media writers live in sim/render (library clasp_render).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()

# Generation with rendering and the clasp-sim tool; pixels only when clasp_render exists.
option(CLASP_SIM_WITH_RENDER "Use clasp_render (if present) for --frames and clasp-sim render" ON)
add_library(clasp_dataset STATIC render_features.cpp dataset_tool.cpp)
target_link_libraries(clasp_dataset PUBLIC clasp_sim)
if(CLASP_SIM_WITH_RENDER AND TARGET clasp_render)
  target_link_libraries(clasp_dataset PUBLIC clasp_render)
  target_compile_definitions(clasp_dataset PUBLIC CLASP_HAVE_RENDER=1)
endif()
add_executable(clasp-sim tools/clasp_sim.cpp)
target_link_libraries(clasp-sim PRIVATE clasp_dataset CLI11::CLI11 spdlog::spdlog)
