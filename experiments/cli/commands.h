// clasp-eval's subcommands, registered by one function per family of measurements; each
// subcommand owns its options and runs from its CLI11 callback (common/cli_app.h).
//   retrieval, probe, sigma                the encoders (retrieval_commands.cpp)
//   caption, label-probe, oracle           the captioner (caption_commands.cpp)
//   generate, imitate                      the behaviour heads (generation_commands.cpp)
//   all, ablations                         docs/results.md and Table (A) (results_commands.cpp)
#pragma once

#include <string>

#include "models/heads/heads.h"

namespace CLI {
class App;
}

namespace clasp::experiments {

void add_retrieval_commands(CLI::App& app);
void add_caption_commands(CLI::App& app);
void add_generation_commands(CLI::App& app);
void add_results_commands(CLI::App& app);

/// Every subcommand above.
void add_eval_commands(CLI::App& app);

/// The heads a command evaluates: `heads_path`, or when empty the heads bundled in `model_path`.
heads::Heads load_heads(const std::string& model_path, const std::string& heads_path);

}  // namespace clasp::experiments
