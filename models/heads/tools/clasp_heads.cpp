// clasp-heads: trains CLASP's heads (models/heads/heads_cli.h lists the subcommands).
#include "common/cli_app.h"
#include "common/heap.h"
#include "models/heads/heads_cli.h"

int main(int argc, char** argv) {
  clasp::keep_freed_memory_for_reuse();  // the training loops reuse their temporaries
  return clasp::run_cli_app(argc, argv, "clasp-heads", "clasp-heads: train the captioner, policy, prior and done head",
                            clasp::heads::add_heads_commands);
}
