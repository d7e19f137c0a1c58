#include "common/cli_app.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/error.h"

namespace clasp {

int run_cli_app(int argc, char** argv, const std::string& program, const std::string& description,
                const std::function<void(CLI::App&)>& add_commands) {
  spdlog::set_default_logger(spdlog::stderr_color_mt(program));
  CLI::App app{description, program};
  app.require_subcommand(1);
  add_commands(app);
  try {
    app.parse(argc, argv);  // runs the chosen subcommand's callback
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace clasp
