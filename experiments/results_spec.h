// The spec behind `clasp-eval all` (experiments/configs/results.json): every model file behind the
// paper's three tables, the seeds and the paper's figures (experiments/results_page.h measures it).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/generation_eval.h"
#include "models/eval/retrieval.h"

namespace clasp::experiments {

struct ResultsSpec {
  /// A model file and, for heads trained apart from it, the heads file ("" = bundled).
  struct Heads {
    std::string model, aux;
  };
  struct RetrievalRow {
    std::string name;
    std::array<double, 4> paper{};  // text R@1, R@5, behaviour R@1, R@5
    std::vector<std::string> models;  // one per training seed
    std::string chart_label;          // the chart's shorter name ("" = name)
  };
  struct CaptionRow {
    std::string name;
    double paper = 0;
    bool decoded = false;                   // the beam's own best (no aligned space to re-rank in)
    std::optional<bool> well_formed_first;  // unset: the heads' "caption" section decides
    std::vector<Heads> seeds;
  };
  struct GenerationRow {
    std::string name;
    GenerationMode mode = GenerationMode::kText;
    std::optional<double> paper;
    std::vector<std::string> models;  // one per training seed; none for random / demonstrator
  };

  /// One run of the total loss with some betas, at the joint row's budget: its encoder's
  /// retrieval, its captions (heads trained apart when its caption term was off) and its
  /// generation (a model with a policy, a prior and a done head).
  struct LossAblationRow {
    std::string name;
    std::array<double, 3> betas{};  // b1 align, b2 caption, b3 policy
    std::string model;
    Heads captions;
    std::string generation;
  };

  std::string root;  // absolute; every path of the spec is relative to it
  std::string doc = "docs/results.md", out = "out/results";
  std::string unseen, fresh;  // dataset directories
  models::RetrievalOptions retrieval;
  std::vector<RetrievalRow> table1;
  int beam = 64, max_length = 24;
  std::vector<CaptionRow> table2;
  int episodes = 300, horizon = 25;
  std::vector<uint64_t> eval_seeds{1, 2, 3};
  std::vector<GenerationRow> table3;
  int sheet_examples = 8;
  std::string caption_sheet, generation_sheet;  // PNGs: Table II's first row, seed 1, unseen; the
                                                // first text row's first model, first eval seed
  std::string chart;                            // PNG: every headline cell against the paper
  std::vector<LossAblationRow> loss_ablations;  // measured as Tables I-III's joint rows are
  std::string ablations, ablations_out;         // Table (A): a tables spec and its output directory

  /// Parses a spec (relative "root": to the spec's directory); unknown keys, bad values -> Error.
  static ResultsSpec load(const std::string& path);
  /// Root-relative path -> absolute.
  std::string path(const std::string& relative) const;
  /// Every file the page reads but Table (A)'s (root-relative): datasets, models, heads.
  std::vector<std::string> inputs() const;
};

/// The inputs (root-relative) that do not exist, in the spec's order.
std::vector<std::string> missing_inputs(const ResultsSpec& spec);

}  // namespace clasp::experiments
