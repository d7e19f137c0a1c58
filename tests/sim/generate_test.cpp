#include "sim/generate.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "sim/instructions.h"
#include "sim/tasks.h"

namespace clasp::sim {
namespace {

uint64_t dataset_hash(const Dataset& d) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& e : d.episodes) {
    for (const auto& s : e.states) h = (h ^ state_hash(s)) * 1099511628211ull;
    for (char c : e.instruction) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  }
  return h;
}

TEST(Generate, OutputIndependentOfThreadCountAndRepeatable) {
  GenerateConfig cfg;
  cfg.episodes = 20;
  cfg.seed = 42;
  cfg.threads = 1;
  const uint64_t one = dataset_hash(generate_dataset(cfg, make_true_state_features));
  cfg.threads = 2;
  const uint64_t two = dataset_hash(generate_dataset(cfg, make_true_state_features));
  cfg.threads = 3;
  const uint64_t three = dataset_hash(generate_dataset(cfg, make_true_state_features));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
  cfg.seed = 43;
  EXPECT_NE(one, dataset_hash(generate_dataset(cfg, make_true_state_features)));
}

TEST(Generate, SameEpisodeSameFinalStateHash) {
  GenerateConfig cfg;
  cfg.seed = 5;
  World w1, w2;
  auto f = make_true_state_features();
  const Episode a = generate_episode(cfg, 17, w1, *f);
  const Episode b = generate_episode(cfg, 17, w2, *f);
  // Reusing a world that already ran other episodes must not change the result either.
  (void)generate_episode(cfg, 3, w1, *f);
  const Episode c = generate_episode(cfg, 17, w1, *f);
  EXPECT_EQ(state_hash(a.states.back()), state_hash(b.states.back()));
  EXPECT_EQ(state_hash(a.states.back()), state_hash(c.states.back()));
  EXPECT_EQ(a.instruction, c.instruction);
}

TEST(Generate, EpisodesAreWellFormed) {
  GenerateConfig cfg;
  cfg.episodes = 25;
  cfg.seed = 8;
  const Dataset d = generate_dataset(cfg, make_true_state_features);
  ASSERT_EQ(d.episodes.size(), 25u);
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    const Episode& e = d.episodes[i];
    EXPECT_EQ(e.id, i);
    EXPECT_EQ(e.label.family, episode_family(i));
    EXPECT_EQ(e.states.size(), e.actions.size() + 1);
    EXPECT_LE(e.num_steps(), cfg.max_steps);
    EXPECT_EQ(e.feature_dim, kStateDim);
    EXPECT_EQ(e.features.size(), e.states.size() * kStateDim);
    const auto parsed = parse_instruction(e.instruction);
    ASSERT_TRUE(parsed.has_value()) << e.instruction;
    EXPECT_EQ(parsed->key(), e.label.key());
    EXPECT_NE(std::find(e.phrasings.begin(), e.phrasings.end(), e.instruction), e.phrasings.end());
    // Features row t is the state vector of state t.
    std::vector<float> v(kStateDim);
    state_vector(e.states.back(), v);
    EXPECT_TRUE(std::equal(v.begin(), v.end(), e.features.end() - kStateDim));
  }
}

TEST(Generate, BadConfigIsRejected) {
  GenerateConfig cfg;
  cfg.threads = 0;
  EXPECT_THROW(generate_dataset(cfg, make_true_state_features), Error);
  cfg.threads = 1;
  cfg.frames = true;  // true-state features have no frames
  cfg.episodes = 1;
  EXPECT_THROW(generate_dataset(cfg, make_true_state_features), Error);
}

}  // namespace
}  // namespace clasp::sim

namespace clasp::sim {
namespace {

// What the models engineer relies on to score behaviour: the task rebuilt from an episode's label
// and first state judges the episode exactly as generation did, and replaying its actions from
// the first state on a fresh World reproduces every recorded state bit for bit.
TEST(Generate, TaskRebuiltFromLabelAgreesAndActionsReplay) {
  GenerateConfig cfg;
  cfg.episodes = 40;
  cfg.seed = 31;
  cfg.threads = 2;
  const Dataset d = generate_dataset(cfg, make_true_state_features);
  for (const auto& e : d.episodes) {
    const Task t = Task::from_label(e.label, e.states.front());
    EXPECT_EQ(t.succeeded(e.states.back()), e.success) << e.label.key();
    EXPECT_EQ(t.label().key(), e.label.key());
    World w;
    w.set_state(e.states.front());
    for (size_t k = 0; k < e.actions.size(); ++k) {
      w.step(e.actions[k]);
      ASSERT_EQ(state_hash(w.state()), state_hash(e.states[k + 1])) << "episode " << e.id << " step " << k;
    }
  }
}

}  // namespace
}  // namespace clasp::sim
