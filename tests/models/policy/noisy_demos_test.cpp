// Noise-injected demonstrations (DART): without noise they are exactly the clean demonstrations
// the dataset generator records; with noise the visited states leave the demonstrator's path
// while every label stays the demonstrator's own (bounded) action, and the demonstrator still
// corrects its way to the goal most of the time.
#include "models/policy/noisy_demos.h"

#include <gtest/gtest.h>

#include "models/policy/rollout.h"
#include "sim/generate.h"
#include "sim/state.h"

namespace clasp::policy {
namespace {

TEST(NoisyDemos, ZeroNoiseReproducesTheCleanDemonstrations) {
  NoisyDemoConfig c;
  c.episodes = 4;
  c.seed = 21;
  c.noise = 0.0;
  const auto demos = noisy_demonstrations(c);
  ASSERT_EQ(demos.size(), 4u);
  sim::GenerateConfig gc;
  gc.episodes = 4;
  gc.seed = 21;
  const sim::Dataset d = sim::generate_dataset(gc, sim::make_true_state_features);
  for (size_t i = 0; i < demos.size(); ++i) {
    models::MatF s, a;
    episode_pairs(d.episodes[i], s, a);
    EXPECT_EQ(demos[i].instruction, d.episodes[i].instruction);
    EXPECT_EQ(demos[i].success, d.episodes[i].success);
    ASSERT_EQ(demos[i].states.rows(), s.rows()) << i;
    EXPECT_EQ(demos[i].states, s) << i;
    EXPECT_EQ(demos[i].actions, a) << i;
    EXPECT_EQ(demos[i].done, episode_done_labels(d.episodes[i])) << i;  // the same done labels
  }
}

TEST(NoisyDemos, NoiseMovesTheStatesNotTheLabels) {
  NoisyDemoConfig c;
  c.episodes = 10;
  c.seed = 21;
  c.noise = 0.0;
  const auto clean = noisy_demonstrations(c);
  c.noise = 0.5;
  const auto noisy = noisy_demonstrations(c);
  const auto again = noisy_demonstrations(c);
  ASSERT_EQ(noisy.size(), clean.size());
  int differ = 0, successes = 0;
  for (size_t i = 0; i < noisy.size(); ++i) {
    EXPECT_EQ(noisy[i].instruction, clean[i].instruction);  // same layouts and tasks
    EXPECT_EQ(noisy[i].states, again[i].states) << "not deterministic";
    differ += noisy[i].states.rows() != clean[i].states.rows() ||
              !noisy[i].states.isApprox(clean[i].states);
    successes += noisy[i].success;
    // Labels are the demonstrator's clean actions: within its step bound (normalised <= 1).
    EXPECT_LE(noisy[i].actions.rowwise().norm().maxCoeff(), 1.0f + 1e-5f);
    EXPECT_TRUE(noisy[i].states.allFinite());
    ASSERT_EQ(noisy[i].done.rows(), noisy[i].states.rows());
    EXPECT_EQ(noisy[i].done(0, 0), 0.0f);  // done from the first success on: monotone
    for (Eigen::Index t = 1; t < noisy[i].done.rows(); ++t)
      EXPECT_GE(noisy[i].done(t, 0), noisy[i].done(t - 1, 0));
  }
  EXPECT_EQ(differ, 10);
  EXPECT_GE(successes, 7) << "the demonstrator should still correct its way to most goals";
}

TEST(NoisyDemos, RejectsBadConfig) {
  NoisyDemoConfig c;
  c.episodes = 1;
  c.noise = -0.1;
  EXPECT_THROW(noisy_demonstrations(c), Error);
  c.noise = 0.3;
  c.max_steps = 0;
  EXPECT_THROW(noisy_demonstrations(c), Error);
}

}  // namespace
}  // namespace clasp::policy
