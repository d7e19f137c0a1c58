# clasp_heads: the heads as one trained artefact (captioner, prior, policy, done head), their
# training on a frozen encoder and jointly with it, and prior-driven generation; clasp-heads is
# the thin main over heads_cli.
add_library(clasp_heads STATIC heads_config.cpp heads.cpp training_data.cpp caption_training.cpp
                               behaviour_training.cpp heads_training.cpp joint_training.cpp generation.cpp)
target_link_libraries(clasp_heads PUBLIC clasp_caption clasp_prior clasp_policy clasp_models clasp_models_train
                                         clasp_sim spdlog::spdlog)
add_library(clasp_heads_cli STATIC heads_cli.cpp)
target_link_libraries(clasp_heads_cli PUBLIC clasp_heads PRIVATE CLI11::CLI11 spdlog::spdlog)
add_executable(clasp-heads tools/clasp_heads.cpp)
target_link_libraries(clasp-heads PRIVATE clasp_heads_cli clasp_cli_app)
