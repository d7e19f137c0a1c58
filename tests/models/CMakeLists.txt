# Tests mirror models/: one gtest binary per source folder. Every layer, loss and network has a
# gradient check through tests/support/gradcheck.
if(NOT TARGET clasp_gradcheck)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../support ${CMAKE_CURRENT_BINARY_DIR}/support)
endif()
clasp_test(models_layers_test LIBS clasp_gradcheck SOURCES
  layers/linear_test.cpp layers/embedding_test.cpp layers/layer_norm_test.cpp
  layers/activations_test.cpp layers/dropout_test.cpp layers/positional_encoding_test.cpp
  layers/l2_normalize_test.cpp layers/attention_test.cpp layers/transformer_block_test.cpp)
clasp_test(models_losses_test LIBS clasp_gradcheck SOURCES
  losses/clip_loss_test.cpp losses/cross_entropy_test.cpp losses/mse_test.cpp
  losses/gaussian_test.cpp losses/bce_test.cpp)
clasp_test(models_gradcheck_test LIBS clasp_gradcheck SOURCES support/gradcheck_test.cpp)
foreach(room caption prior policy heads)
  add_subdirectory(${room})
endforeach()
clasp_test(models_nets_test LIBS clasp_gradcheck SOURCES nets/text_encoder_test.cpp
  nets/behaviour_encoder_test.cpp nets/gaussian_head_test.cpp nets/clasp_net_test.cpp nets/mlp_test.cpp
  nets/transformer_stack_test.cpp)
clasp_test(models_core_test LIBS clasp_models SOURCES core/checkpoint_test.cpp
  optim/adamw_test.cpp text/tokenizer_test.cpp config_test.cpp)
if(TARGET clasp_models_train)
  clasp_test(models_retrieval_test LIBS clasp_models_train SOURCES eval/retrieval_test.cpp
    eval/field_probe_test.cpp eval/sigma_stats_test.cpp)
  clasp_test(models_train_data_test LIBS clasp_models_train SOURCES train/batch_order_test.cpp
    train/word_dropout_test.cpp train/text_negatives_test.cpp train/episode_data_test.cpp
    train/curves_test.cpp)
  # The model API on a fresh (untrained) small model.
  clasp_test(models_clasp_model_test LIBS clasp_models_train SOURCES clasp_model_test.cpp)
  # Trains small models for a few dozen epochs: ~25 s of CPU.
  clasp_test(models_train_test LIBS clasp_models_train SOURCES train/trainer_test.cpp LABEL slow)
endif()
if(TARGET clasp_models_train)
  clasp_test(models_shipped_model_test LIBS clasp_models_train SOURCES shipped_model_test.cpp)
endif()
