// Word dropout to <unk>: special tokens survive, the rate is about p, p = 0 draws nothing.
#include "models/train/word_dropout.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "models/text/tokenizer.h"

namespace clasp::models {
namespace {

TEST(WordDropout, ReplacesWordsAtRateAndKeepsSpecialTokens) {
  Rng rng(7);
  int words = 0, dropped = 0;
  for (int n = 0; n < 2000; ++n) {
    std::vector<int> ids = {Tokenizer::kBos, 10, 11, 12, 13, Tokenizer::kEos, Tokenizer::kPad};
    drop_words_to_unk(ids, 0.1, rng);
    ASSERT_EQ(ids.front(), Tokenizer::kBos);
    ASSERT_EQ(ids[5], Tokenizer::kEos);
    ASSERT_EQ(ids[6], Tokenizer::kPad);
    for (int k = 1; k <= 4; ++k) {
      ++words;
      if (ids[k] == Tokenizer::kUnk) ++dropped;
      else ASSERT_EQ(ids[k], 9 + k);
    }
  }
  EXPECT_NEAR(static_cast<double>(dropped) / words, 0.1, 0.015);
}

TEST(WordDropout, ZeroDrawsNothingAndBadRatesAreRefused) {
  Rng a(3), b(3);
  std::vector<int> ids = {Tokenizer::kBos, 10, 11, Tokenizer::kEos};
  const auto before = ids;
  drop_words_to_unk(ids, 0.0, a);
  EXPECT_EQ(ids, before);
  EXPECT_EQ(a.next_u64(), b.next_u64());
  EXPECT_THROW(drop_words_to_unk(ids, 1.0, a), Error);
  EXPECT_THROW(drop_words_to_unk(ids, -0.1, a), Error);
}

}  // namespace
}  // namespace clasp::models
