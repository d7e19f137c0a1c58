clasp_test(sim_render_test
  SOURCES camera_test.cpp renderer_test.cpp footprint_raster_test.cpp layout_test.cpp frame_encoder_test.cpp media_test.cpp
  encoder_eval_test.cpp
  LIBS clasp_render)
