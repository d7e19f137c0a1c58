#include "sim/instructions.h"

#include <gtest/gtest.h>

#include <set>

#include "common/error.h"
#include "sim/tasks.h"

namespace clasp::sim {
namespace {

TEST(Instructions, EveryPhrasingOfEveryLabelParsesBack) {
  size_t total = 0;
  for (const auto& l : all_labels()) {
    const auto phrasings = all_phrasings(l);
    ASSERT_FALSE(phrasings.empty()) << l.key();
    for (const auto& p : phrasings) {
      const auto parsed = parse_instruction(p);
      ASSERT_TRUE(parsed.has_value()) << p;
      ASSERT_EQ(parsed->key(), l.key()) << p;
    }
    total += phrasings.size();
  }
  // 56 + 72 + 128 + 448 + (8 x 63 named avoid sets + 16 group/rest) labels.
  EXPECT_EQ(all_labels().size(), 56u + 72u + 128u + 448u + 8u * 63u + 16u);
  EXPECT_GT(total, 30000u);
}

// Phrasing counts follow LT's template and synonym lists (notes section 3).
TEST(Instructions, CountsMatchLanguageTableLists) {
  EXPECT_EQ(all_phrasings(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3)).size(), 16u);  // 4 verbs x 4 preps
  size_t absolute = 0;
  for (const auto& loc : absolute_locations())
    absolute += all_phrasings(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 0, -1, std::string(loc.name))).size();
  EXPECT_EQ(absolute, 31u * 4u);  // 31 location synonyms x 4 push verbs
  size_t relative = 0;
  for (auto d : direction_names())
    for (const char* m : {"/near", "/far"})
      relative += all_phrasings(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 0, -1, std::string(d) + m)).size();
  EXPECT_EQ(relative, 3u * 864u);  // LT: 864 per (block, verb)
  size_t block_relative = 0;
  for (auto d : direction_names())
    block_relative += all_phrasings(SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 0, 1, std::string(d))).size();
  EXPECT_EQ(block_relative, 5u * 26u);  // 5 verbs x 26 phrases
}

TEST(Instructions, TemplatesReadAsExpected) {
  const auto b2b = all_phrasings(SemanticLabel::make(TaskFamily::kBlockToBlock, 0, 3));
  EXPECT_NE(std::find(b2b.begin(), b2b.end(), "push the red moon next to the blue cube"), b2b.end());
  const auto rel = all_phrasings(SemanticLabel::make(TaskFamily::kBlockToRelativeLocation, 7, -1, "up_left/near"));
  EXPECT_NE(std::find(rel.begin(), rel.end(), "slightly move the yellow pentagon up and then to the left"), rel.end());
  EXPECT_NE(std::find(rel.begin(), rel.end(), "push the yellow pentagon upwards and left a little bit"), rel.end());
  SemanticLabel sep = SemanticLabel::make(TaskFamily::kSeparateBlocks, 5);
  sep.avoid_blocks = {6, 3};
  const auto s = all_phrasings(sep);
  EXPECT_NE(std::find(s.begin(), s.end(), "separate the green star from the blue cube and yellow star"), s.end());
  const auto top = all_phrasings(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 4, -1, "top"));
  EXPECT_NE(std::find(top.begin(), top.end(), "slide the green cube towards your base"), top.end());
}

TEST(Instructions, ParserNormalisesCasePunctuationAndSpace) {
  const auto p = parse_instruction("  Push the RED moon,   next to the blue-cube! ");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->key(), "block2block:red_moon:blue_cube");
  EXPECT_EQ(normalise_text("A, B,  and C."), "a b and c");
  EXPECT_FALSE(parse_instruction("make me a sandwich").has_value());
  EXPECT_FALSE(parse_instruction("").has_value());
  EXPECT_FALSE(parse_instruction("push the red moon next to the red moon").has_value());
}

TEST(Instructions, SampledInstructionIsOneOfThePhrasings) {
  Rng rng(5);
  const auto l = SemanticLabel::make(TaskFamily::kBlockToBlockRelativeLocation, 2, 4, "down");
  const auto all = all_phrasings(l);
  std::set<std::string> seen;
  for (int i = 0; i < 200; ++i) {
    const std::string s = sample_instruction(l, rng);
    EXPECT_NE(std::find(all.begin(), all.end(), s), all.end());
    seen.insert(s);
  }
  EXPECT_GT(seen.size(), all.size() / 2);
}

TEST(Instructions, BadLabelsThrow) {
  EXPECT_THROW(all_phrasings(SemanticLabel::make(TaskFamily::kBlockToBlock, 9, 1)), Error);
  EXPECT_THROW(all_phrasings(SemanticLabel::make(TaskFamily::kBlockToAbsoluteLocation, 1, -1, "moon")), Error);
  EXPECT_THROW(all_phrasings(SemanticLabel::make(TaskFamily::kSeparateBlocks, 1)), Error);  // no avoid set
}

}  // namespace
}  // namespace clasp::sim
