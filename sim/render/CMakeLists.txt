# Renderer (OSMesa), frame encoder and media writers (OpenCV). Never link OpenGL::GL / -lGL here:
# glvnd's gl* would shadow OSMesa's (docs/rendering.md, notes gotcha 6).
add_library(clasp_render STATIC
  camera.cpp renderer.cpp footprint_raster.cpp frame_encoder.cpp layout.cpp encoder_eval.cpp media.cpp)
target_link_libraries(clasp_render
  PUBLIC clasp_sim opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::OSMESA)

# clasp-render-demo: the README's board picture and the encoder accuracy figures.
add_executable(clasp-render-demo tools/render_demo.cpp)
target_link_libraries(clasp-render-demo PRIVATE clasp_render CLI11::CLI11 spdlog::spdlog)
