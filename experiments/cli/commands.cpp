#include "experiments/cli/commands.h"

namespace clasp::experiments {

void add_eval_commands(CLI::App& app) {
  add_retrieval_commands(app);
  add_caption_commands(app);
  add_generation_commands(app);
  add_results_commands(app);
}

heads::Heads load_heads(const std::string& model_path, const std::string& heads_path) {
  return heads::Heads::load(heads_path.empty() ? model_path : heads_path);
}

}  // namespace clasp::experiments
