// Evaluation of behaviour generation (the paper's Table III, measured automatically): from freshly
// set-up episodes of a split, run random exploration, the policy on the instruction's text
// embedding, or the policy on a prior sample z ~ p(z | s_0), and count useful trajectories
// (policy/rollout.h) and, for text, task success; the scripted demonstrator on the same episodes
// gives the success ceiling.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/clasp_model.h"
#include "models/heads/heads.h"
#include "sim/episode.h"
#include "sim/state.h"

namespace clasp::experiments {
enum class GenerationMode { kRandom, kText, kPrior, kDemonstrator };
/// "random" | "text" | "prior" | "demonstrator"; anything else -> clasp::Error.
GenerationMode parse_generation_mode(const std::string& name);

/// When a generated behaviour ends (policy/rollout.h, StopRule): kAuto = the done head if the
/// heads have one, else the full horizon; kNone = the full horizon; kDone = the done head (heads
/// without one -> clasp::Error); kOracle = the task's own success predicate (a diagnostic:
/// the ceiling of a perfect done head); kStill = the policy's own action norm falls below
/// stop_still_action (no head needed).
enum class StopMode { kAuto, kNone, kDone, kOracle, kStill };
/// "auto" | "none" | "done" | "oracle" | "still"; anything else -> clasp::Error.
StopMode parse_stop_mode(const std::string& name);

struct GenerationEval {
  int episodes = 0, useful = 0, success = 0;
  // Why a trajectory is not useful, and whether the task still holds at the end (success counts
  // the predicate at any step): diagnostics beside the paper's figures.
  int pushed_off = 0, still = 0, final_success = 0;
  int stopped = 0;      // behaviours the stop rule ended before the horizon
  long steps = 0;       // control steps executed, all episodes
  long prior_draws = 0;  // prior mode: samples drawn (PriorDrawConfig resampling), all episodes
  std::array<int, sim::kNumTaskFamilies> family_episodes{}, family_success{};
  std::array<int, sim::kNumTaskFamilies> family_final_success{}, family_useful{};
  double useful_rate() const { return episodes ? double(useful) / episodes : 0; }
  double success_rate() const { return episodes ? double(success) / episodes : 0; }
  nlohmann::json to_json() const;
};
/// One generated behaviour, for diagnosis (GenerationOptions::traces): the embedding it followed
/// and what the heads said about it at the start state, with the outcome.
struct GenerationTrace {
  int index = 0;
  std::string instruction;        // the layout's command (text mode follows it, prior ignores it)
  sim::SemanticLabel label;       // its label
  sim::BoardState start;          // s_0
  std::vector<float> z;           // the embedding the policy followed (after normalising)
  double raw_norm = 0;            // |z| before normalising (prior samples)
  double done_p0 = -1;            // p(done | z, s_0, s_0); -1 without a done head
  double action0 = 0;             // |pi(z, s_0)| (normalised action units, before clipping)
  double mean_action = 0;         // mean |executed action| / kOracleMaxStep
  int samples = 1;                // prior draws made (resampling)
  double reach = -1;              // policy::imagined_reach of z over the draw rule's steps (15 if 0)
  double done_max = -1;           // the largest p(done | z, s_0, s_t) over the visited states
  double align_end = -2;          // cos(z_b of the whole behaviour, z) (text and prior modes)
  int useful_step = -1;           // first step whose state would be useful if the behaviour ended there
  int off_step = -1;              // first step with a block pushed off the board
  int steps = 0, stopped_at = -1;
  bool useful = false, success = false, moved = false, pushed_off = false;
};

struct GenerationOptions {
  GenerationMode mode = GenerationMode::kText;
  int episodes = 200;
  uint64_t seed = 1;         // episode layouts (sim::setup_episode) and sampling noise
  std::string split = "unseen";
  int horizon = 100;         // control steps per generated behaviour (at most)
  StopMode stop = StopMode::kAuto;
  double stop_threshold = 0;                     // > 0: override the done head's threshold
  int stop_patience = 0;                         // > 0: override the done head's patience
  int stop_hold = -1;                            // 0 / 1: override the done head's hold
  double stop_still_action = 0;                  // > 0: kStill's action-norm threshold
  double stop_align = -1;                        // >= 0: override done.align (0: off)
  double prior_temperature = 0;                  // > 0: override the heads' prior.temperature
  int prior_normalise = -1;                      // 0 / 1: override the heads' prior.normalise
  int prior_resample = 0;                        // > 0: override the heads' prior.resample
  int prior_reject_done = -1;                    // 0 / 1: override prior.reject_done
  double prior_min_action = -1;                  // >= 0: override prior.min_action
  int prior_reach_steps = -1;                    // >= 0: override prior.reach_steps
  double prior_reach_distance = 0;               // > 0: override prior.reach_distance
  int prior_horizon = -1;                        // >= 0: override prior.horizon (0: `horizon`)
  /// Called after each episode with its command, the states visited (start first) and the
  /// outcome (for contact sheets); may be empty.
  std::function<void(int index, const std::string& instruction,
                     const std::vector<sim::BoardState>& states, bool useful, bool success)>
      on_episode;
  std::vector<GenerationTrace>* traces = nullptr;  // when set: one record per episode
};
/// Runs `options.episodes` generated behaviours (heads/model unused for random/demonstrator).
GenerationEval evaluate_generation(const models::ClaspModel* model, const heads::Heads* heads,
                                   const GenerationOptions& options);

}  // namespace clasp::experiments
