// `clasp-eval all`: docs/results.md, regenerated from one spec (experiments/configs/results.json).
// The spec names every model file behind the paper's three tables, the seeds and the paper's
// figures, so the page is reproducible from the shipped configs:
//   Table I    retrieval (gallery 15 x 200, ip, strict) of each row's models on the unseen split;
//   Table II   caption accuracy (exact label, "describes the behaviour", well-formed) of each row's
//              training seeds on the unseen split and on fresh episodes of the training tasks;
//   Table III  useful trajectories at the paper-comparable horizon over evaluation seeds, and the
//              commanded task's success by family (the scripted demonstrator as the ceiling);
//   ablations  the total loss with the caption or the policy term off, at the joint row's budget;
//   (A)        the same ablations and more, small-budget joint runs of a tables spec
//              (experiments/ablations.h);
// plus, beside it, a chart of the headline cells against the paper's figures and two contact
// sheets (captioned unseen behaviours, text-conditioned behaviours).
// A missing input is an error listing it: experiments/reproduce.sh trains every one by its script
// (hours for the full set on 2 cores) and then runs `clasp-eval all`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/caption_eval.h"
#include "experiments/generation_eval.h"
#include "experiments/imitation_eval.h"
#include "experiments/results_spec.h"
#include "models/eval/retrieval.h"

namespace clasp::experiments {

struct ResultsOptions {
  bool train_ablations = false;  // train Table (A)'s missing runs in-process (~25 min)
  int threads = 1;             // Table (A)'s in-process training (its results depend on it)
};

/// Measures every cell; writes the page (spec.doc), the contact sheets and spec.out/results.json
/// (every figure per seed) and returns that JSON. Missing inputs -> Error listing them.
nlohmann::json run_results(const ResultsSpec& spec, const ResultsOptions& options);

/// The page for a results JSON: the tables, each cell against the paper's figure.
std::string results_markdown(const ResultsSpec& spec, const nlohmann::json& results);

/// "a / b / c (mean ± sd)" of percentages, one decimal (sample sd); one value: itself.
std::string seed_cell(const std::vector<double>& values);

}  // namespace clasp::experiments
