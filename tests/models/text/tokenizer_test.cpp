#include "models/text/tokenizer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace clasp::models {
namespace {

TEST(Tokenizer, NormalisesCasePunctuationAndSpacing) {
  EXPECT_EQ(Tokenizer::normalize("  Push the RED moon,  to the   left!! "),
            "push the red moon to the left");
  EXPECT_EQ(Tokenizer::normalize("slide-the\tblue_cube."), "slide the blue cube");
  EXPECT_EQ(Tokenizer::normalize("?!"), "");
}

TEST(Tokenizer, BuildsADeterministicVocabularyAndEncodesAnything) {
  const std::vector<std::string> corpus{"push the red moon", "push the blue cube",
                                        "Move the red star."};
  const Tokenizer tok = Tokenizer::build(corpus);
  EXPECT_EQ(tok.word(Tokenizer::kNumSpecial), "the");  // most frequent first
  EXPECT_EQ(tok.word(Tokenizer::kNumSpecial + 1), "push");
  const auto ids = tok.encode("PUSH the red zebra");
  ASSERT_EQ(ids.size(), 6u);
  EXPECT_EQ(ids.front(), Tokenizer::kBos);
  EXPECT_EQ(ids.back(), Tokenizer::kEos);
  EXPECT_EQ(ids[4], Tokenizer::kUnk);
  EXPECT_EQ(tok.decode(ids), "push the red <unk>");
  EXPECT_THROW(tok.encode("  ...  "), Error);
  const auto cut = tok.encode("push the red moon push the red moon", true, true, 4);
  ASSERT_EQ(cut.size(), 4u);
  EXPECT_EQ(cut.back(), Tokenizer::kEos);
  const std::vector<int> bad{999};
  EXPECT_THROW(tok.decode(bad), Error);
}

TEST(Tokenizer, JsonRoundTripAndCorruptJson) {
  const std::vector<std::string> corpus{"a b c", "c d"};
  const Tokenizer tok = Tokenizer::build(corpus);
  const Tokenizer back = Tokenizer::from_json(tok.to_json());
  EXPECT_EQ(back.size(), tok.size());
  EXPECT_EQ(back.encode("d c b a"), tok.encode("d c b a"));
  EXPECT_THROW(Tokenizer::from_json(nlohmann::json::parse(R"({"words":["a","a"]})")), Error);
  EXPECT_THROW(Tokenizer::from_json(nlohmann::json::parse(R"({"w":[]})")), Error);
}

}  // namespace
}  // namespace clasp::models
