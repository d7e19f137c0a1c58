// Evaluation of the auxiliary heads (the paper's Tables II and III, measured automatically):
//   caption accuracy: each episode's behaviour embedding (its mean) is captioned by beam search,
//     the caption parsed with the instruction grammar and compared with the episode's label;
//   generation: from freshly set-up episodes of a split, run random exploration, the policy on
//     the instruction's text embedding, or the policy on a prior sample z ~ p(z | s_0), and count
//     useful trajectories (policy/rollout.h) and, for text, task success; the scripted
//     demonstrator on the same episodes gives the success ceiling.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/caption/aux_heads.h"
#include "models/clasp_model.h"
#include "sim/episode.h"
#include "sim/episode_io.h"

namespace clasp::caption {

struct CaptionExample {
  std::string truth, caption;
  bool well_formed = false, correct = false;
  double log_prob = 0;
};
struct CaptionEval {
  int episodes = 0, correct = 0, well_formed = 0;
  std::vector<CaptionExample> examples;  // every episode, in dataset order
  double accuracy() const { return episodes ? double(correct) / episodes : 0; }
  double well_formed_share() const { return episodes ? double(well_formed) / episodes : 0; }
  nlohmann::json to_json(size_t max_examples = 20) const;
};
/// Captions every episode of `data` (beam `beam`, max `max_length` tokens).
CaptionEval evaluate_captions(const models::ClaspModel& model, const AuxHeads& heads,
                              const sim::Dataset& data, int beam, int max_length);

enum class GenerationMode { kRandom, kText, kPrior, kDemonstrator };
/// "random" | "text" | "prior" | "demonstrator"; anything else -> clasp::Error.
GenerationMode parse_generation_mode(const std::string& name);

struct GenerationEval {
  int episodes = 0, useful = 0, success = 0;
  std::array<int, sim::kNumTaskFamilies> family_episodes{}, family_success{};
  double useful_rate() const { return episodes ? double(useful) / episodes : 0; }
  double success_rate() const { return episodes ? double(success) / episodes : 0; }
  nlohmann::json to_json() const;
};
struct GenerationOptions {
  GenerationMode mode = GenerationMode::kText;
  int episodes = 200;
  uint64_t seed = 1;         // episode layouts (sim::setup_episode) and sampling noise
  std::string split = "unseen";
  int horizon = 100;         // control steps per generated behaviour
};
/// Runs `options.episodes` generated behaviours (heads/model unused for random/demonstrator).
GenerationEval evaluate_generation(const models::ClaspModel* model, const AuxHeads* heads,
                                   const GenerationOptions& options);

}  // namespace clasp::caption
