#include "common/checksum.h"

#include <gtest/gtest.h>

#include <string>

namespace clasp {
namespace {

TEST(Crc32c, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32c(s.data(), s.size()), 0xE3069283u);  // RFC 3720 check value
}

TEST(Crc32c, IncrementalEqualsOneShot) {
  std::string s(1000, '\0');
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(i * 31 + 7);
  const uint32_t whole = crc32c(s.data(), s.size());
  uint32_t part = crc32c(s.data(), 333);
  part = crc32c(s.data() + 333, s.size() - 333, part);
  EXPECT_EQ(whole, part);
}

TEST(Crc32c, DetectsASingleBitFlip) {
  std::string s(4096, 'x');
  const uint32_t before = crc32c(s.data(), s.size());
  s[1234] ^= 0x10;
  EXPECT_NE(before, crc32c(s.data(), s.size()));
}

}  // namespace
}  // namespace clasp
