# Tests for models/caption (beam search, causal LM, mapper, captioner).
if(NOT TARGET clasp_caption)
  return()
endif()
if(NOT TARGET clasp_gradcheck)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../../support ${CMAKE_BINARY_DIR}/tests/support_caption)
endif()
clasp_test(models_caption_test LIBS clasp_caption clasp_gradcheck SOURCES
  beam_search_test.cpp causal_lm_test.cpp mapper_test.cpp
  captioner_test.cpp)
