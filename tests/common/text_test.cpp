// common/text: the one normalisation the tokenizer and the instruction parser share.
#include "common/text.h"

#include <gtest/gtest.h>

namespace clasp {
namespace {

TEST(NormaliseText, LowerCasesAndCollapsesSeparators) {
  EXPECT_EQ(normalise_text("Push the  red-moon!"), "push the red moon");
  EXPECT_EQ(normalise_text("  MOVE\tthe\nBlue,,square  "), "move the blue square");
  EXPECT_EQ(normalise_text("rotate 90 degrees"), "rotate 90 degrees");
  EXPECT_EQ(normalise_text("a.b_c"), "a b c");
}

TEST(NormaliseText, EmptyAndSeparatorOnlyInputGiveEmpty) {
  EXPECT_EQ(normalise_text(""), "");
  EXPECT_EQ(normalise_text(" \t!?-- "), "");
}

TEST(NormaliseText, NonAsciiBytesAreSeparatorsAndTheResultIsAFixedPoint) {
  EXPECT_EQ(normalise_text("caf\xc3\xa9 red"), "caf red");
  for (const char* s : {"Push the  red-moon!", "x", "  A  B  ", "1-2-3"}) {
    const std::string once = normalise_text(s);
    EXPECT_EQ(normalise_text(once), once) << s;
  }
}

}  // namespace
}  // namespace clasp
