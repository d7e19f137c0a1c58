#pragma once
// The auxiliary heads' command line: train, joint, all, ablations, bundle, caption, probe, oracle, imitate,
// generate (usage at the top of aux_cli.cpp). One implementation behind two executables:
// clasp-eval-aux runs all of it; clasp-eval, built with the heads, forwards the evaluation
// subcommands the tables use (caption, generate, all, ablations) so that they sit beside its
// retrieval.
#include <string>
#include <vector>

namespace clasp::caption {

// Parses argv (argv[1] is the subcommand) and runs it; the process exit code: 0 on success, 1 on
// a clasp::Error (logged to stderr), CLI11's code on a bad command line. `program` names the
// logger.
int run_aux_cli(int argc, char** argv, const std::string& program);

// The subcommands clasp-eval forwards to run_aux_cli, with the line its --help shows for each.
struct ForwardedCommand {
  const char* name;
  const char* description;
};
const std::vector<ForwardedCommand>& forwarded_eval_commands();
bool is_forwarded_eval_command(const std::string& name);

}  // namespace clasp::caption
