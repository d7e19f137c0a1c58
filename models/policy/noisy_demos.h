// Noise-injected demonstrations (DART, Laskey et al. 2017; an option beyond the paper): the
// scripted demonstrator drives the board, but the action EXECUTED each step is its action plus
// Gaussian noise, while the pair recorded is (state, the demonstrator's clean action). The states
// visited then include the small deviations a cloned policy makes in closed loop, each labelled
// with the demonstrator's correction: the standard remedy for compounding error in behaviour
// cloning, where clean demonstrations only show states on the demonstrator's own path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/core/tensor.h"
#include "sim/split.h"

namespace clasp::policy {

struct NoisyDemoConfig {
  uint64_t episodes = 0;
  uint64_t seed = 3003;  // layouts and tasks: sim::setup_episode on `split` with this seed
  sim::Split split = sim::Split::kTrain;
  double noise = 0.3;    // std of the per-axis executed-action noise, in units of kOracleMaxStep
  int max_steps = 200;   // as the clean demonstrations (sim::GenerateConfig)
  int extra_steps = 3;   // idle steps after success, labelled with the zero action
};

struct NoisyDemo {
  std::string instruction;       // the episode's command (one train phrasing of its label)
  models::MatF states, actions;  // (T, kStateDim) visited states, (T, 2) clean normalised actions
  models::MatF done;             // (T, 1): 1 from the first state in which the task holds on
  bool success = false;          // the task's predicate held at the end
};

/// `config.episodes` noisy demonstrations, deterministic in the config (single thread). Bad
/// values (negative noise, non-positive max_steps) -> clasp::Error.
std::vector<NoisyDemo> noisy_demonstrations(const NoisyDemoConfig& config);

}  // namespace clasp::policy
