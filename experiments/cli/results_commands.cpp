// clasp-eval all [--spec experiments/configs/results.json] [--threads N]
//   docs/results.md, every table, measured from the model files the spec names
//   (experiments/results_page.h); `bash experiments/reproduce.sh` trains any that are missing first.
// clasp-eval ablations --spec experiments/configs/tables.json --out DIR [--no-reuse] [--threads N]
//   Table (A): small-budget joint runs of the total loss, each term off in turn (experiments/ablations.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "experiments/ablations.h"
#include "experiments/cli/commands.h"
#include "experiments/results_page.h"

namespace clasp::experiments {
namespace {

void add_all(CLI::App& app) {
  struct Args {
    std::string spec = "experiments/configs/results.json";
    int threads = 1;
    bool train_ablations = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("all", "docs/results.md: every table, regenerated from a results spec");
  c->add_option("--spec", a->spec, "results spec JSON (its paths relative to its \"root\")")->capture_default_str();
  c->add_option("--threads", a->threads, "Eigen/OpenMP threads for Table (A)'s training")->check(CLI::Range(1, 64));
  c->add_flag("--train-ablations", a->train_ablations, "train Table (A)'s missing runs in-process (~25 min)");
  c->callback([a] {
    ResultsOptions o;
    o.threads = a->threads;
    o.train_ablations = a->train_ablations;
    const auto spec = ResultsSpec::load(a->spec);
    run_results(spec, o);
    std::cout << "wrote " << spec.path(spec.doc) << "\n";
  });
}

void add_ablations(CLI::App& app) {
  struct Args {
    std::string spec, out;
    bool no_reuse = false;
    int threads = 1;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("ablations", "Table (A): joint runs of a tables spec, each term off in turn");
  c->add_option("--spec", a->spec, "tables spec JSON (experiments/configs/tables.json)")->required();
  c->add_option("--out", a->out, "output directory (data/, runs/, results.md, PNGs)")->required();
  c->add_flag("--no-reuse", a->no_reuse, "regenerate data and retrain runs even if present");
  c->add_option("--threads", a->threads, "Eigen/OpenMP threads for training")->check(CLI::Range(1, 64));
  c->callback([a] {
    TablesOptions o;
    o.out_dir = a->out;
    o.reuse = !a->no_reuse;
    o.threads = a->threads;
    std::cout << tables_markdown(run_tables(TablesSpec::load(a->spec), o));
  });
}

}  // namespace

void add_results_commands(CLI::App& app) {
  add_all(app);
  add_ablations(app);
}

}  // namespace clasp::experiments
