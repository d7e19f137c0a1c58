// `clasp-eval ablations`: Table (A) of docs/results.md, joint runs of the paper's total loss
// at a small budget with each auxiliary term switched off in turn, measured on Tables I-III
// (I retrieval, II captioning, III generation), from one spec file (experiments/configs/tables.json)
// and its seeds (`clasp-eval all` embeds its tables in the page, experiments/results_page.h):
//   1. datasets: a train split and an unseen split (clasp-sim's generator, true-state features);
//   2. runs: each spec run (a CLASP config and the betas of b1 L_align + b2 L_caption + b3 L_pi)
//      trained jointly for every seed into one bundle file (model + heads). A head whose term is
//      switched off (b2 = 0 or b3 = 0) is trained afterwards on the frozen encoder, so every run
//      can caption and generate; the ablation measures what the joint term did to the encoder;
//   3. per run and seed: retrieval on unseen (gallery 15, ip), caption accuracy on unseen (beam),
//      text-conditioned and prior generation on unseen layouts; random exploration and the
//      scripted demonstrator per seed;
//   4. results.json (every figure per seed), results.md (the tables: mean +- sample sd over seeds;
//      both rewritten after every run, so an interrupted run leaves the tables of what finished)
//      and two contact sheets (captions.png: unseen behaviours with their captions;
//      generated.png: text-conditioned behaviours with their commands).
// With `reuse`, runs whose bundle exists are not retrained (so the tables regenerate from shipped
// runs in minutes).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/caption_eval.h"
#include "experiments/contact_sheets.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "sim/state.h"

namespace clasp::experiments {

struct TablesSpec {
  struct Split {
    uint64_t episodes = 0, seed = 0;
  };
  struct Run {
    std::string name;    // row name, file stem
    std::string config;  // CLASP config JSON (relative paths: to the spec's directory)
    double beta_align = 1, beta_caption = 1, beta_policy = 1;
    std::vector<uint64_t> seeds;  // empty: the spec's seeds
  };
  Split train{2000, 1001}, unseen{300, 2002};
  std::vector<uint64_t> seeds{1, 2, 3};
  int epochs = 20;            // overrides the CLASP configs' train.epochs
  nlohmann::json clasp;       // JSON merge patch applied to every run's CLASP config (e.g. dropout)
  nlohmann::json aux;         // heads::HeadsConfig JSON (sizes, LM/prior steps); betas come from the run
  std::vector<Run> runs;
  int beam = 5, max_length = 24;
  int generation_episodes = 300;  // per mode, run and seed
  int horizon = 100;
  int gallery = 15, galleries = 200;
  int sheet_examples = 8;

  /// Parses a spec; unknown keys, bad values, missing configs -> clasp::Error.
  static TablesSpec load(const std::string& path);
};

struct TablesOptions {
  std::string out_dir;  // data/, runs/, results.json, results.md, captions.png, generated.png
  bool reuse = true;    // keep existing datasets and run bundles
  bool progress = true;
  int threads = 1;      // Eigen/OpenMP threads for training (results depend on it)
};

/// Where a run's bundle for one seed lives under out_dir (runs/<name>-s<seed>.model), and every
/// bundle of a spec in run order.
std::string run_bundle(const std::string& out_dir, const TablesSpec::Run& run, uint64_t seed);
std::vector<std::string> run_bundles(const TablesSpec& spec, const std::string& out_dir);

/// Runs everything above; returns the results JSON (also written to out_dir/results.json).
nlohmann::json run_tables(const TablesSpec& spec, const TablesOptions& options);
/// The markdown tables of a results JSON.
std::string tables_markdown(const nlohmann::json& results);

}  // namespace clasp::experiments
