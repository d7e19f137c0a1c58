# Tests for models/prior (conditional RealNVP).
if(NOT TARGET clasp_prior)
  return()
endif()
clasp_test(models_prior_test LIBS clasp_prior clasp_gradcheck SOURCES real_nvp_test.cpp)
# Tiny matrices: OpenMP/Eigen threads only add spin-wait overhead on the shared 2-core machine
# (measured: the cloning test takes 59 s with default threads, 1.2 s with one).
set_tests_properties(models_prior_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
