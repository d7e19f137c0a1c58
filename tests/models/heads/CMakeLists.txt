# Tests for models/heads: the bundle and its config, training on a frozen encoder, joint training,
# and the shipped heads' quality floors on freshly generated data. One OpenMP thread: the runs are
# bit-reproducible and tiny.
clasp_test(models_heads_test LIBS clasp_experiments SOURCES heads_test.cpp heads_config_test.cpp
  caption_training_test.cpp behaviour_training_test.cpp generation_test.cpp)
clasp_test(models_joint_training_test LIBS clasp_experiments clasp_gradcheck SOURCES joint_training_test.cpp)
clasp_test(models_shipped_heads_test LIBS clasp_experiments SOURCES shipped_heads_test.cpp)
set_tests_properties(models_heads_test models_joint_training_test models_shipped_heads_test
                     PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
# clasp-heads through the executable: a clear error on a missing model.
add_test(NAME models_clasp_heads_error_test
         COMMAND clasp-heads train --model ${CMAKE_BINARY_DIR}/no-such.model --data ${CMAKE_BINARY_DIR}
                 --out ${CMAKE_BINARY_DIR}/no-such.heads)
set_tests_properties(models_clasp_heads_error_test PROPERTIES LABELS unit TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "no-such.model: cannot open")
