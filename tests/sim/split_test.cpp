#include "sim/split.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "sim/generate.h"
#include "sim/instructions.h"

namespace clasp::sim {
namespace {

TEST(Split, EveryTrainLabelKeepsTrainPhrasingsAndEveryPhrasingHasOneSplit) {
  int held_labels = 0;
  for (const auto& l : all_labels()) {
    if (label_held_out(l)) {
      ++held_labels;
      EXPECT_TRUE(split_phrasings(l, Split::kTrain).empty()) << l.key();
      continue;
    }
    const auto train = split_phrasings(l, Split::kTrain), unseen = split_phrasings(l, Split::kUnseen);
    EXPECT_FALSE(train.empty()) << l.key();
    EXPECT_EQ(train.size() + unseen.size(), all_phrasings(l).size());
  }
  // Some, not most, labels are held out.
  EXPECT_GT(held_labels, static_cast<int>(all_labels().size() / 20));
  EXPECT_LT(held_labels, static_cast<int>(all_labels().size() / 3));
}

TEST(Split, RuleIsTheDocumentedOne) {
  SemanticLabel l;
  l.family = TaskFamily::kBlockToBlock;
  l.block = 1;  // red pentagon: held out for block2block
  l.target_block = 0;
  EXPECT_TRUE(label_held_out(l));
  l.block = 0;
  l.target_block = 3;  // anchor == pushed + 3
  EXPECT_TRUE(label_held_out(l));
  l.target_block = 4;
  EXPECT_FALSE(label_held_out(l));
  EXPECT_TRUE(phrasing_held_out("slide the red moon to the green cube"));
  EXPECT_TRUE(phrasing_held_out("push the red moon close to the green cube"));
  EXPECT_FALSE(phrasing_held_out("push the red moon to the green cube"));
  EXPECT_EQ(split_of(l, "push the red moon to the green cube"), Split::kTrain);
  EXPECT_EQ(split_of(l, "slide the red moon to the green cube"), Split::kUnseen);
  EXPECT_EQ(parse_split("unseen"), Split::kUnseen);
  EXPECT_THROW(parse_split("test"), Error);
}

TEST(Split, GeneratedSplitsAreDisjointInTheHeldOutSense) {
  GenerateConfig cfg;
  cfg.episodes = 150;
  cfg.seed = 11;
  cfg.threads = 2;
  const Dataset train = generate_dataset(cfg, make_true_state_features);
  for (const auto& e : train.episodes) {
    EXPECT_FALSE(label_held_out(e.label)) << e.label.key();
    for (const auto& p : e.phrasings) EXPECT_FALSE(phrasing_held_out(p)) << p;
    EXPECT_EQ(split_of(e.label, e.instruction), Split::kTrain);
  }
  cfg.split = Split::kUnseen;
  const Dataset unseen = generate_dataset(cfg, make_true_state_features);
  int held_labels = 0;
  for (const auto& e : unseen.episodes) {
    EXPECT_EQ(split_of(e.label, e.instruction), Split::kUnseen) << e.instruction;
    held_labels += label_held_out(e.label);
    EXPECT_EQ(e.phrasings, all_phrasings(e.label));
  }
  EXPECT_GT(held_labels, 30);   // about half of 150
  EXPECT_LT(held_labels, 120);  // and the rest are seen labels with held-out words
}

}  // namespace
}  // namespace clasp::sim
