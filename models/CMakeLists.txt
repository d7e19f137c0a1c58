# clasp_models: the neural-network core (layers, losses, optimiser, checkpoints), the CLASP
# encoders, training and retrieval evaluation. Layers are templated on the scalar (float, double).
add_library(clasp_models STATIC
  clasp_model.cpp
  config.cpp
  core/checkpoint.cpp
  layers/activations.cpp
  layers/attention.cpp
  layers/dropout.cpp
  layers/embedding.cpp
  layers/l2_normalize.cpp
  layers/layer_norm.cpp
  layers/linear.cpp
  layers/positional_encoding.cpp
  layers/transformer_block.cpp
  losses/bce.cpp
  losses/clip_loss.cpp
  losses/cross_entropy.cpp
  losses/gaussian.cpp
  losses/mse.cpp
  nets/behaviour_encoder.cpp
  nets/clasp_net.cpp
  nets/gaussian_head.cpp
  nets/mlp.cpp
  nets/text_encoder.cpp
  nets/transformer_stack.cpp
  optim/adamw.cpp
  text/tokenizer.cpp
)
target_link_libraries(clasp_models PUBLIC clasp_common Eigen3::Eigen OpenMP::OpenMP_CXX
                                          nlohmann_json::nlohmann_json spdlog::spdlog)

# Training and evaluation need episodes (clasp_sim) and draw curves with OpenCV.
add_library(clasp_models_train STATIC
  eval/field_probe.cpp
  eval/retrieval.cpp
  eval/sigma_stats.cpp
  train/batch_order.cpp
  train/curves.cpp
  train/episode_data.cpp
  train/text_negatives.cpp
  train/trainer.cpp
  train/word_dropout.cpp
)
target_link_libraries(clasp_models_train PUBLIC clasp_models clasp_sim opencv_core opencv_imgproc
                                                opencv_imgcodecs)
add_executable(clasp-train tools/clasp_train.cpp)
target_link_libraries(clasp-train PRIVATE clasp_models_train CLI11::CLI11)

add_executable(clasp-model-export tools/clasp_model_export.cpp)
target_link_libraries(clasp-model-export PRIVATE clasp_models CLI11::CLI11)

# The rooms above the core: captioning (caption/), the behaviour nets (policy/, prior/) and the
# heads as one trained artefact with their training (heads/).
add_subdirectory(caption)
add_subdirectory(policy)
add_subdirectory(prior)
add_subdirectory(heads)
