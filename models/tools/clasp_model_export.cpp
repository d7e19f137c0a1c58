// clasp-model-export --model IN --out OUT
// Rewrites a model file without its optimiser state (AdamW moments, training history): the
// inference-only file that ships (about a third of the size of a training checkpoint).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "models/clasp_model.h"

int main(int argc, char** argv) {
  CLI::App app{"clasp-model-export: strip training state from a CLASP model file"};
  std::string in, out;
  app.add_option("--model", in, "model file written by clasp-train")->required();
  app.add_option("--out", out, "inference-only model file to write")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    clasp::models::ClaspModel::load(in).save(out);
    spdlog::info("wrote {}", out);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
