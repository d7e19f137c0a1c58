// Both Store implementations: durability across reopen, torn-tail recovery (stand-in log), and
// agreement of the stand-in exact store with the real Flat index on the shared scores.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/rng.h"
#include "server/standin.h"
#ifdef CLASP_HAVE_INDEX
#include "server/index_store.h"
#endif

namespace clasp::server {
namespace {

std::string temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("clasp-store-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

StoredEntry random_entry(Rng& rng, uint32_t dim, int i) {
  StoredEntry e;
  for (uint32_t d = 0; d < dim; ++d) {
    e.embedding.mean.push_back(static_cast<float>(rng.normal()));
    e.embedding.sigma.push_back(static_cast<float>(0.1 + rng.uniform()));
  }
  e.label = "label" + std::to_string(i % 3);
  e.instruction = "instruction " + std::to_string(i);
  return e;
}

TEST(LogStore, SurvivesReopenAndDropsATornTail) {
  const std::string dir = temp_dir("log");
  Rng rng(1);
  std::vector<StoredEntry> added;
  {
    LogStore s(8, dir);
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
  LogStore s(8, dir);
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

TEST(LogStore, RefusesAForeignFile) {
  const std::string dir = temp_dir("foreign");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/store.log") << "not a log at all";
  EXPECT_THROW(LogStore(8, dir), Error);
  std::filesystem::remove_all(dir);
}

#ifdef CLASP_HAVE_INDEX
TEST(IndexStore, SurvivesReopenAndMatchesTheStandinStore) {
  const std::string dir = temp_dir("index");
  Rng rng(2);
  LogStore reference(8, "");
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
#endif

}  // namespace
}  // namespace clasp::server
