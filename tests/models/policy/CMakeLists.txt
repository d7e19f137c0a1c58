# Tests for models/policy (behaviour generator and rollouts).
if(NOT TARGET clasp_policy)
  return()
endif()
clasp_test(models_policy_test LIBS clasp_policy clasp_gradcheck SOURCES policy_test.cpp)
# Tiny matrices: OpenMP/Eigen threads only add spin-wait overhead on the shared 2-core machine
# (measured: the cloning test takes 59 s with default threads, 1.2 s with one).
set_tests_properties(models_policy_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# DART-style noise-injected demonstrations (the demonstrator on a noisy board).
clasp_test(models_policy_dart_test LIBS clasp_policy SOURCES noisy_demos_test.cpp)
set_tests_properties(models_policy_dart_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
