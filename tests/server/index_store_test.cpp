// The Store over the real index: durability across reopen, ids continuing after a restart, label
// filters, and agreement with the exact test double (tests/support/engine_doubles.h) on the
// shared scores.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "common/rng.h"
#include "server/index_store.h"
#include "tests/support/engine_doubles.h"

namespace clasp::server {
namespace {

using testing::random_entry;

std::string temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("clasp-store-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

TEST(IndexStore, SurvivesReopenAndMatchesTheExactStore) {
  const std::string dir = temp_dir("index");
  Rng rng(2);
  testing::ExactLogStore reference(8, "");
  {
    IndexStore s("Flat", 8, dir);
    for (int i = 0; i < 50; ++i) {
      auto e = random_entry(rng, 8, i);
      EXPECT_EQ(s.add(e), reference.add(e));
    }
  }
  IndexStore s("Flat", 8, dir);
  ASSERT_EQ(s.size(), 50u);
  api::Embedding q{random_entry(rng, 8, 0).embedding};
  for (const char* score : {"cosine", "ip", "w2"}) {
    auto a = s.search(q, 5, score, "");
    auto b = reference.search(q, 5, score, "");
    ASSERT_EQ(a.size(), 5u);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].id, b[i].id) << score << " rank " << i;
      EXPECT_NEAR(a[i].score, b[i].score, 1e-3f * (1 + std::abs(b[i].score)));
      EXPECT_EQ(a[i].label, b[i].label);
    }
  }
  auto filtered = s.search(q, 100, "cosine", "label1");
  EXPECT_FALSE(filtered.empty());
  for (const auto& h : filtered) EXPECT_EQ(h.label, "label1");
  EXPECT_EQ(s.add(random_entry(rng, 8, 50)), 50u);  // ids continue after a restart
  s.flush();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clasp::server
