// clasp-eval: every measurement of clasp's models, and docs/results.md (experiments/cli/commands.h
// lists the subcommands; `clasp-eval NAME --help` their options).
#include "common/cli_app.h"
#include "common/heap.h"
#include "experiments/cli/commands.h"

int main(int argc, char** argv) {
  clasp::keep_freed_memory_for_reuse();  // caption and encode loops reuse their temporaries
  return clasp::run_cli_app(argc, argv, "clasp-eval", "clasp-eval: evaluate CLASP models and their heads",
                            clasp::experiments::add_eval_commands);
}
