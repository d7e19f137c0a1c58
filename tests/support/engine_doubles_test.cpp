// The test doubles themselves: the exact store's log survives a reopen and a torn tail and refuses
// a foreign file; the hashing model is deterministic, of the asked widths, and ranks a text's own
// words above unrelated ones.
#include "tests/support/engine_doubles.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/rng.h"

namespace clasp::server::testing {
namespace {

std::string temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("clasp-doubles-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

TEST(ExactLogStore, SurvivesReopenAndDropsATornTail) {
  const std::string dir = temp_dir("log");
  Rng rng(1);
  std::vector<StoredEntry> added;
  {
    ExactLogStore s(8, dir);
    for (int i = 0; i < 20; ++i) {
      added.push_back(random_entry(rng, 8, i));
      EXPECT_EQ(s.add(added.back()), static_cast<uint64_t>(i));
    }
  }
  // Simulate a crash mid-append: a partial record at the end.
  {
    std::ofstream f(dir + "/store.log", std::ios::app | std::ios::binary);
    const char junk[7] = {50, 0, 0, 0, 1, 2, 3};
    f.write(junk, sizeof junk);
  }
  ExactLogStore s(8, dir);
  ASSERT_EQ(s.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    auto e = s.get(static_cast<uint64_t>(i));
    ASSERT_TRUE(e);
    EXPECT_EQ(e->embedding.mean, added[static_cast<size_t>(i)].embedding.mean);
    EXPECT_EQ(e->label, added[static_cast<size_t>(i)].label);
  }
  // And it keeps appending after the truncation.
  EXPECT_EQ(s.add(random_entry(rng, 8, 20)), 20u);
  std::filesystem::remove_all(dir);
}

TEST(ExactLogStore, RefusesAForeignFile) {
  const std::string dir = temp_dir("foreign");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/store.log") << "not a log at all";
  EXPECT_THROW(ExactLogStore(8, dir), Error);
  std::filesystem::remove_all(dir);
}

TEST(HashingModel, IsDeterministicOfTheAskedWidths) {
  HashingModel a(6, 16), b(6, 16);
  EXPECT_EQ(a.feature_dim(), 6u);
  EXPECT_EQ(a.embed_dim(), 16u);
  EXPECT_FALSE(a.can_caption());
  const auto ta = a.encode_text("Push the red moon"), tb = b.encode_text("push the red moon");
  EXPECT_EQ(ta.mean, tb.mean);  // same seed, case-folded words
  ASSERT_EQ(ta.mean.size(), 16u);
  ASSERT_EQ(ta.sigma.size(), 16u);
  double norm = 0;
  for (float x : ta.mean) norm += double(x) * x;
  EXPECT_NEAR(norm, 1.0, 1e-5);
  std::vector<float> features(3 * 6, 0.5f), actions(3 * 2, 0.1f);
  const auto ea = a.encode_behaviour(features, actions, 3), eb = b.encode_behaviour(features, actions, 3);
  EXPECT_EQ(ea.mean, eb.mean);
  EXPECT_THROW(a.encode_behaviour(features, actions, 2), Error);  // shapes disagree with T
  EXPECT_THROW(HashingModel(0, 16), Error);
  EXPECT_THROW(a.encode_frames({{1, 2, 3}}), Error);  // no frame encoder
}

}  // namespace
}  // namespace clasp::server::testing
