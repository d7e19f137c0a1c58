# Tests for models/prior (conditional RealNVP).
if(NOT TARGET clasp_prior)
  return()
endif()
clasp_test(models_prior_test LIBS clasp_prior clasp_gradcheck SOURCES real_nvp_test.cpp)
