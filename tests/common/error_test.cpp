// common/error: the two tiers of failure. CLASP_CHECK* throw clasp::Error with a code and a message
// built from their arguments (only on failure); CLASP_ASSERT aborts naming the expression.
#include "common/error.h"

#include <string>

#include <gtest/gtest.h>

namespace clasp {
namespace {

TEST(Error, CodeNamesMatchTheWireStatusNames) {
  EXPECT_STREQ(error_code_name(ErrorCode::kInvalidArgument), "invalid_argument");
  EXPECT_STREQ(error_code_name(ErrorCode::kNotFound), "not_found");
  EXPECT_STREQ(error_code_name(ErrorCode::kCorrupt), "corrupt");
  EXPECT_STREQ(error_code_name(ErrorCode::kUnsupported), "unsupported");
  EXPECT_STREQ(error_code_name(ErrorCode::kIo), "io");
  EXPECT_STREQ(error_code_name(ErrorCode::kBusy), "busy");
  EXPECT_STREQ(error_code_name(ErrorCode::kInternal), "internal");
  EXPECT_STREQ(error_code_name(static_cast<ErrorCode>(0)), "unknown");
  EXPECT_EQ(static_cast<int>(ErrorCode::kInvalidArgument), 1);
  EXPECT_EQ(static_cast<int>(ErrorCode::kInternal), 7);
}

TEST(Error, CheckThrowsInvalidArgumentWithTheConcatenatedMessage) {
  const int k = 0;
  try {
    CLASP_CHECK(k >= 1, "k must be >= 1, got ", k, " (", 2.5, ")");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_STREQ(e.what(), "k must be >= 1, got 0 (2.5)");
  }
}

TEST(Error, CheckCodeCarriesItsCodeAndIsARuntimeError) {
  try {
    CLASP_CHECK_CODE(false, ErrorCode::kCorrupt, "bad magic");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    const auto* err = dynamic_cast<const Error*>(&e);
    ASSERT_NE(err, nullptr);
    EXPECT_EQ(err->code(), ErrorCode::kCorrupt);
    EXPECT_STREQ(e.what(), "bad magic");
  }
}

TEST(Error, MessageIsBuiltOnlyOnFailure) {
  int built = 0;
  auto costly = [&] { ++built; return std::string("x"); };
  CLASP_CHECK(true, costly());
  CLASP_CHECK_CODE(1 + 1 == 2, ErrorCode::kIo, costly());
  EXPECT_EQ(built, 0);
  EXPECT_THROW(CLASP_CHECK(false, costly()), Error);
  EXPECT_EQ(built, 1);
}

TEST(ErrorDeathTest, AssertAbortsNamingExpressionAndMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const int n = 3;
  EXPECT_DEATH(CLASP_ASSERT(n == 4, "n was ", n), "CLASP_ASSERT\\(n == 4\\) failed at .*error_test.cpp:[0-9]+ n was 3");
  EXPECT_DEATH(CLASP_ASSERT(n < 0), "CLASP_ASSERT\\(n < 0\\) failed");
  CLASP_ASSERT(n == 3, "never printed");  // holds: nothing happens
}

}  // namespace
}  // namespace clasp
