// sim/episode: family names and the canonical label key retrieval counts semantic hits by.
#include "sim/episode.h"

#include <gtest/gtest.h>

namespace clasp::sim {
namespace {

TEST(Episode, FamilyNames) {
  EXPECT_EQ(family_name(TaskFamily::kBlockToBlock), "block2block");
  EXPECT_EQ(family_name(TaskFamily::kBlockToAbsoluteLocation), "block2absolutelocation");
  EXPECT_EQ(family_name(TaskFamily::kBlockToRelativeLocation), "block2relativelocation");
  EXPECT_EQ(family_name(TaskFamily::kBlockToBlockRelativeLocation), "block2block_relative_location");
  EXPECT_EQ(family_name(TaskFamily::kSeparateBlocks), "separate_blocks");
  EXPECT_EQ(family_name(static_cast<TaskFamily>(9)), "unknown");
}

TEST(Episode, LabelKeysSpellEveryField) {
  EXPECT_EQ(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3).key(), "block2block:red_moon:blue_cube");
  EXPECT_EQ(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 7, -1, "top_left").key(),
            "block2absolutelocation:yellow_pentagon:top_left");
  EXPECT_EQ(SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 1, 2, "left").key(),
            "block2block_relative_location:red_pentagon:blue_moon:left");
  EXPECT_EQ(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, -1, -1, "up/far").key(),
            "block2relativelocation:none:up/far");
  EXPECT_EQ(SemanticLabel::make(TaskFamily::kBlockToBlock, 42).key(), "block2block:none");  // out of range
}

TEST(Episode, AvoidBlocksAreOrderFreeInKeysAndEquality) {
  SemanticLabel a = SemanticLabel::make(TaskFamily::kSeparateBlocks, 4);
  a.avoid_blocks = {6, 1, 3};
  SemanticLabel b = a;
  b.avoid_blocks = {3, 6, 1};
  EXPECT_EQ(a.key(), "separate_blocks:green_cube:from:red_pentagon:blue_cube:yellow_star");
  EXPECT_EQ(a, b);
  b.avoid_blocks = {3, 6};
  EXPECT_FALSE(a == b);
  EXPECT_FALSE(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3) == SemanticLabel::make(TaskFamily::kBlockToBlock, 3, 0));
}

TEST(Episode, StepsCountActions) {
  Episode e;
  EXPECT_EQ(e.num_steps(), 0);
  e.actions = {{0.01, 0}, {0, -0.01}, {0, 0}};
  e.states.resize(4);
  EXPECT_EQ(e.num_steps(), 3);
}

}  // namespace
}  // namespace clasp::sim
