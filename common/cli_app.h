// The frame every clasp command-line tool runs in: logs on stderr (so --json output on stdout
// stays parseable), subcommands registered by small functions that each own their options and
// their run callback, and a clasp::Error turned into a logged message and exit code 1.
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace clasp {

/// Runs `app` (already populated with subcommands by `add_commands`) on argv: CLI11's exit code
/// on a bad command line, 1 on a clasp::Error or std::exception (logged), else 0.
int run_cli_app(int argc, char** argv, const std::string& program, const std::string& description,
                const std::function<void(CLI::App&)>& add_commands);

}  // namespace clasp
