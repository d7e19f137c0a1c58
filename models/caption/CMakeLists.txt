# clasp_caption: beam search / greedy decoding, the frozen causal LM, the CLIPCap-style mapper and
# the captioner built from them. Links the models core (layers, losses).
if(TARGET clasp_caption)
  return()
endif()
add_library(clasp_caption STATIC
  beam_search.cpp
  causal_lm.cpp
  mapper.cpp
  captioner.cpp
)
target_link_libraries(clasp_caption PUBLIC clasp_models clasp_sim)

# clasp_aux: the heads as one artefact (captioner + prior + policy), their trainer on a frozen
# CLASP encoder, joint training, the Table I-III evaluations, Table (A)'s ablation runner and the
# results page `all` writes (contact sheets through clasp_render); clasp-eval-aux is its thin CLI.
add_library(clasp_aux STATIC aux_heads.cpp aux_train.cpp joint_train.cpp aux_eval.cpp tables.cpp
                      results_page.cpp results_chart.cpp)
target_link_libraries(clasp_aux PUBLIC clasp_caption clasp_prior clasp_policy clasp_models clasp_models_train
                                       clasp_sim clasp_render spdlog::spdlog)
# clasp_aux_cli: their command line, one implementation behind clasp-eval-aux and the evaluation
# subcommands clasp-eval forwards (caption, generate, all, ablations).
add_library(clasp_aux_cli STATIC aux_cli.cpp)
target_link_libraries(clasp_aux_cli PUBLIC clasp_aux PRIVATE CLI11::CLI11 spdlog::spdlog)
add_executable(clasp-eval-aux tools/clasp_eval_aux.cpp)
target_link_libraries(clasp-eval-aux PRIVATE clasp_aux_cli)
if(TARGET clasp-eval)
  target_link_libraries(clasp-eval PRIVATE clasp_aux_cli)
  target_compile_definitions(clasp-eval PRIVATE CLASP_EVAL_WITH_AUX=1)
endif()
