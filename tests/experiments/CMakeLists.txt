# Tests for experiments/: Table (A)'s runner and the results page on tiny configurations, and
# clasp-eval through the executable (a run on the demonstrator; clear errors on a missing model
# and a missing spec).
clasp_test(experiments_eval_test LIBS clasp_experiments SOURCES caption_eval_test.cpp generation_eval_test.cpp
  contact_sheets_test.cpp)
set_tests_properties(experiments_eval_test PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
clasp_test(experiments_ablations_test LIBS clasp_experiments SOURCES ablations_test.cpp LABEL e2e)
clasp_test(experiments_results_page_test LIBS clasp_experiments SOURCES results_page_test.cpp LABEL e2e)
set_tests_properties(experiments_ablations_test experiments_results_page_test
                     PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
add_test(NAME experiments_clasp_eval_generate_test
         COMMAND clasp-eval generate --mode demonstrator --episodes 4 --horizon 40 --seed 1 --json)
set_tests_properties(experiments_clasp_eval_generate_test PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "OMP_NUM_THREADS=1"
                     PASS_REGULAR_EXPRESSION "\"episodes\":4,.*\"mode\":\"demonstrator\"")
add_test(NAME experiments_clasp_eval_caption_error_test
         COMMAND clasp-eval caption --model ${CMAKE_BINARY_DIR}/no-such.model --data ${CMAKE_BINARY_DIR})
set_tests_properties(experiments_clasp_eval_caption_error_test PROPERTIES LABELS unit TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "no-such.model: cannot open")
add_test(NAME experiments_clasp_eval_all_error_test
         COMMAND clasp-eval all --spec ${CMAKE_BINARY_DIR}/no-such-spec.json)
set_tests_properties(experiments_clasp_eval_all_error_test PROPERTIES LABELS unit TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "cannot open results spec")
