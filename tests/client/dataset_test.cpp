// Episodes to wire requests (client/dataset.h): a behaviour is the episode's first T feature rows
// and its T actions, or its first T frames; instruction and label key go with an ingest.
#include "client/dataset.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::client {
namespace {

// T actions, (T+1) feature rows of width f (row t filled with t), T+1 frames if asked.
sim::Episode episode(int steps, int f, bool frames = false) {
  sim::Episode e;
  e.id = 7;
  e.instruction = "push the red moon up";
  e.label = sim::SemanticLabel::make(sim::TaskFamily::kBlockToRelativeLocation, 0, -1, "up");
  for (int t = 0; t < steps; ++t) e.actions.push_back({0.01 * t, -0.02 * t});
  e.feature_dim = f;
  for (int t = 0; t <= steps; ++t)
    for (int j = 0; j < f; ++j) e.features.push_back(static_cast<float>(t));
  if (frames)
    for (int t = 0; t <= steps; ++t) e.frames.push_back({static_cast<uint8_t>(t), 1, 2});
  return e;
}

TEST(Dataset, TrajectoryIsTheFirstTStatesAndTheTActions) {
  const auto t = to_trajectory(episode(3, 2));
  EXPECT_EQ(t.steps, 3u);
  EXPECT_EQ(t.feature_dim, 2u);
  EXPECT_EQ(t.features, (std::vector<float>{0, 0, 1, 1, 2, 2}));  // the state after the last action is dropped
  ASSERT_EQ(t.actions.size(), 6u);
  EXPECT_FLOAT_EQ(t.actions[2], 0.01f);
  EXPECT_FLOAT_EQ(t.actions[5], -0.04f);
  EXPECT_TRUE(t.frames.empty());
}

TEST(Dataset, FramesWhenAskedAndPresent) {
  const auto with = to_trajectory(episode(2, 2, true), true);
  EXPECT_EQ(with.feature_dim, 0u);
  EXPECT_TRUE(with.features.empty());
  ASSERT_EQ(with.frames.size(), 2u);
  EXPECT_EQ(with.frames[1][0], 1);
  // Asked for frames, none stored: the features.
  EXPECT_EQ(to_trajectory(episode(2, 2), true).features.size(), 4u);
}

TEST(Dataset, IngestCarriesShardInstructionAndLabelKey) {
  const sim::Episode e = episode(2, 3);
  const auto r = to_ingest(e, 2);
  EXPECT_EQ(r.shard, 2u);
  EXPECT_EQ(r.instruction, e.instruction);
  EXPECT_EQ(r.label, e.label.key());
  EXPECT_EQ(r.behaviour.steps, 2u);
}

TEST(Dataset, MalformedEpisodesAreRefused) {
  EXPECT_THROW(to_trajectory(episode(0, 2)), Error);  // no actions
  sim::Episode short_features = episode(3, 2);
  short_features.features.resize(4);
  EXPECT_THROW(to_trajectory(short_features), Error);
  sim::Episode no_features = episode(3, 2);
  no_features.feature_dim = 0;
  EXPECT_THROW(to_trajectory(no_features), Error);
  sim::Episode few_frames = episode(3, 2, true);
  few_frames.frames.resize(2);
  EXPECT_THROW(to_trajectory(few_frames, true), Error);
}

}  // namespace
}  // namespace clasp::client
