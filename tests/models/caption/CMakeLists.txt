# Tests for models/caption (beam search, causal LM, mapper, captioner). Tiny matrices: OpenMP/Eigen
# threads only add spin-wait overhead on the shared 2-core machine (measured: the cloning test
# takes 59 s with default threads, 1.2 s with one).
clasp_test(models_caption_test LIBS clasp_caption clasp_gradcheck SOURCES
  beam_search_test.cpp causal_lm_test.cpp mapper_test.cpp captioner_test.cpp)
set_tests_properties(models_caption_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# The decoder's key/value cache against the full recompute (logits, steps, beams).
clasp_test(models_caption_decode_test LIBS clasp_caption SOURCES incremental_decode_test.cpp)
set_tests_properties(models_caption_decode_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
