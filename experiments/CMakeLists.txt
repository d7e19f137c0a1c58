# clasp_experiments: the measurements behind docs/results.md: caption, generation and imitation
# evaluation of the heads, Table (A)'s ablations, the results page and its chart; clasp-eval is
# the thin main over experiments/cli.
add_library(clasp_experiments STATIC caption_eval.cpp contact_sheets.cpp imitation_eval.cpp generation_eval.cpp ablations.cpp
                                     results_page.cpp results_spec.cpp results_chart.cpp)
target_link_libraries(clasp_experiments PUBLIC clasp_heads clasp_models_train clasp_render spdlog::spdlog)
add_library(clasp_eval_cli STATIC cli/commands.cpp cli/retrieval_commands.cpp cli/caption_commands.cpp
                                  cli/generation_commands.cpp cli/results_commands.cpp)
target_link_libraries(clasp_eval_cli PUBLIC clasp_experiments PRIVATE CLI11::CLI11 spdlog::spdlog)
add_executable(clasp-eval tools/clasp_eval.cpp)
target_link_libraries(clasp-eval PRIVATE clasp_eval_cli clasp_cli_app)
