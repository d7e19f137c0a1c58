#include "sim/describes.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/error.h"
#include "sim/generate.h"
#include "sim/instructions.h"
#include "sim/tasks.h"
#include "tests/sim/spread_layout.h"

namespace clasp::sim {
namespace {

BoardState spread() { return testing::spread_layout(); }

Episode two_states(const BoardState& first, const BoardState& last) {
  Episode e;
  e.states = {first, last};
  e.actions = {{0, 0}};
  return e;
}

TEST(Describes, TheCommandMustBeAchievedByTheBehaviourNotBeforeIt) {
  const BoardState s0 = spread();
  BoardState s1 = s0;
  s1.blocks[0].position = {s0.blocks[5].position.x + 0.045, s0.blocks[5].position.y};
  const Episode e = two_states(s0, s1);
  EXPECT_TRUE(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 5), e));
  EXPECT_FALSE(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3), e));  // not there
  EXPECT_FALSE(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 1, 5), e));  // did not move
  EXPECT_FALSE(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 0), e));  // no anchor
  // The same end, reached from a start where it already held, is no description of the behaviour.
  EXPECT_FALSE(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 5), two_states(s1, s1)));
  // Another family can describe the same push: block 0 ended below block 5 (+x is down).
  EXPECT_TRUE(label_describes(
      SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 0, 5, "down"), e));
  EXPECT_FALSE(label_describes(
      SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 0, 5, "up"), e));
}

TEST(Describes, SeparateBlocksMustNameTheFirstStatesOwnAvoidSet) {
  BoardState s0 = spread();
  s0.blocks[2].position = {0.30, s0.blocks[3].position.y - 0.05};  // 2 joined to 3 only
  SemanticLabel right = SemanticLabel::make(TaskFamily::kSeparateBlocks, 3);
  right.avoid_blocks = {2};
  const Task t = Task::from_label(right, s0);
  ASSERT_EQ(t.label(), right);
  BoardState s1 = s0;
  s1.blocks[3].position = t.live_target(s0);
  const Episode e = two_states(s0, s1);
  EXPECT_TRUE(label_describes(right, e));
  SemanticLabel wrong = right;
  wrong.avoid_blocks = {4};
  EXPECT_FALSE(label_describes(wrong, e));
  // Block 4 has no joined neighbour: the command cannot be posed, and that is no error.
  EXPECT_FALSE(label_describes(SemanticLabel::make(TaskFamily::kSeparateBlocks, 4), e));
}

TEST(Describes, EverySuccessfulDemonstrationIsDescribedByItsOwnLabelAndFewOthers) {
  for (const Split split : {Split::kTrain, Split::kUnseen}) {
    GenerateConfig cfg;
    cfg.split = split;
    cfg.episodes = 40;  // 8 per family
    cfg.seed = 77;
    const Dataset d = generate_dataset(cfg, make_true_state_features);
    int successes = 0;
    for (const auto& e : d.episodes) {
      EXPECT_EQ(label_describes(e.label, e), e.success) << e.label.key();
      successes += e.success;
      const double chance = describing_label_share(e);
      EXPECT_LT(chance, 0.05) << e.label.key();  // a random label rarely describes a behaviour
      // The share counts exactly the labels listed, each one the oracle's verdict, own included.
      const auto listed = describing_labels(e);
      EXPECT_DOUBLE_EQ(chance, double(listed.size()) / double(all_labels().size()));
      for (const auto& l : listed) EXPECT_TRUE(label_describes(l, e)) << l.key();
      EXPECT_EQ(std::count(listed.begin(), listed.end(), e.label), e.success ? 1 : 0);
      if (e.success) {
        EXPECT_GT(chance, 0.0);
      }
      // A label about a block that stayed put describes nothing.
      for (int b = 0; b < kNumBlocks; ++b) {
        if (distance(e.states.front().blocks[b].position, e.states.back().blocks[b].position) > 1e-4) continue;
        SemanticLabel other = e.label;
        other.block = static_cast<int8_t>(b);
        EXPECT_FALSE(label_describes(other, e)) << other.key();
      }
    }
    EXPECT_GT(successes, 30);
  }
}

TEST(Describes, AnEpisodeWithoutAnEndStateIsAnError) {
  Episode e;
  e.states = {spread()};
  EXPECT_THROW(label_describes(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 5), e), Error);
}

}  // namespace
}  // namespace clasp::sim
