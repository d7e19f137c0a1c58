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
clasp_test(models_aux_test LIBS clasp_aux SOURCES aux_test.cpp)
set_tests_properties(models_aux_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
clasp_test(models_joint_test LIBS clasp_aux clasp_gradcheck SOURCES joint_test.cpp)
set_tests_properties(models_joint_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# Tiny matrices: OpenMP/Eigen threads only add spin-wait overhead on the shared 2-core machine
# (measured: the cloning test takes 59 s with default threads, 1.2 s with one).
set_tests_properties(models_caption_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# The decoder's key/value cache against the full recompute (logits, steps, beams).
clasp_test(models_caption_decode_test LIBS clasp_caption SOURCES incremental_decode_test.cpp)
set_tests_properties(models_caption_decode_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# Quality floors of the shipped heads on freshly generated data (captions, generation).
clasp_test(models_shipped_heads_test LIBS clasp_aux SOURCES shipped_heads_test.cpp)
set_tests_properties(models_shipped_heads_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
clasp_test(models_tables_test LIBS clasp_aux SOURCES tables_test.cpp LABEL e2e)
set_tests_properties(models_tables_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
clasp_test(models_results_page_test LIBS clasp_aux SOURCES results_page_test.cpp LABEL e2e)
set_tests_properties(models_results_page_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# The issue's interface: clasp-eval, built with the heads, forwards caption / generate / all /
# ablations to their command line (models/caption/aux_cli.h). A run on the demonstrator, and clear
# errors on a missing model and a missing spec, through the clasp-eval executable itself.
if(TARGET clasp-eval)
  add_test(NAME models_clasp_eval_generate_test
           COMMAND clasp-eval generate --mode demonstrator --episodes 4 --horizon 40 --seed 1 --json)
  set_tests_properties(models_clasp_eval_generate_test PROPERTIES LABELS unit TIMEOUT 60
                       ENVIRONMENT "OMP_NUM_THREADS=1"
                       PASS_REGULAR_EXPRESSION "\"episodes\":4,.*\"mode\":\"demonstrator\"")
  add_test(NAME models_clasp_eval_caption_error_test
           COMMAND clasp-eval caption --model ${CMAKE_BINARY_DIR}/no-such.model --data ${CMAKE_BINARY_DIR})
  set_tests_properties(models_clasp_eval_caption_error_test PROPERTIES LABELS unit TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "no-such.model: cannot open")
  add_test(NAME models_clasp_eval_all_error_test
           COMMAND clasp-eval all --spec ${CMAKE_BINARY_DIR}/no-such-spec.json)
  set_tests_properties(models_clasp_eval_all_error_test PROPERTIES LABELS unit TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "cannot open results spec")
endif()
