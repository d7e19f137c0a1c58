#include "sim/episode_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "sim/generate.h"

namespace clasp::sim {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("clasp_sim_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

Dataset small_dataset() {
  GenerateConfig cfg;
  cfg.episodes = 12;
  cfg.seed = 99;
  Dataset d = generate_dataset(cfg, make_true_state_features);
  d.episodes[3].frames.assign(d.episodes[3].states.size(), std::vector<uint8_t>{1, 2, 3, 4, 5});
  return d;
}

void expect_equal(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.label.key(), b.label.key());
  EXPECT_EQ(a.instruction, b.instruction);
  EXPECT_EQ(a.phrasings, b.phrasings);
  EXPECT_EQ(a.success, b.success);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (size_t t = 0; t < a.states.size(); ++t) EXPECT_EQ(state_hash(a.states[t]), state_hash(b.states[t]));
  ASSERT_EQ(a.actions.size(), b.actions.size());
  for (size_t t = 0; t < a.actions.size(); ++t) {
    EXPECT_EQ(a.actions[t].x, b.actions[t].x);
    EXPECT_EQ(a.actions[t].y, b.actions[t].y);
  }
  EXPECT_EQ(a.feature_dim, b.feature_dim);
  EXPECT_EQ(a.features, b.features);
  EXPECT_EQ(a.frames, b.frames);
}

TEST(EpisodeIo, RoundTrip) {
  const std::string dir = temp_dir("rt");
  const Dataset d = small_dataset();
  save_dataset(dir, d);
  EXPECT_TRUE(fs::exists(dir + "/manifest.json"));
  const Dataset back = load_dataset(dir);
  EXPECT_EQ(back.split, d.split);
  ASSERT_EQ(back.episodes.size(), d.episodes.size());
  for (size_t i = 0; i < d.episodes.size(); ++i) expect_equal(d.episodes[i], back.episodes[i]);
  std::ifstream m(dir + "/manifest.json");
  const std::string text((std::istreambuf_iterator<char>(m)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"count\": 12"), std::string::npos);
  EXPECT_NE(text.find("success_per_family"), std::string::npos);
  fs::remove_all(dir);
}

std::string error_of(const std::string& dir) {
  try {
    load_dataset(dir);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeIo, TruncatedFileIsRejectedNamingFileAndFault) {
  const std::string dir = temp_dir("trunc");
  save_dataset(dir, small_dataset());
  const std::string path = dir + "/episodes.bin";
  const auto size = fs::file_size(path);
  for (uintmax_t keep : {uintmax_t{10}, uintmax_t{40}, size / 2, size - 1}) {
    fs::resize_file(path, keep);
    const std::string msg = error_of(dir);
    EXPECT_NE(msg.find("episodes.bin"), std::string::npos) << msg;
    EXPECT_FALSE(msg.empty());
    save_dataset(dir, small_dataset());
  }
  fs::remove_all(dir);
}

TEST(EpisodeIo, CorruptedByteIsRejected) {
  const std::string dir = temp_dir("corrupt");
  save_dataset(dir, small_dataset());
  const std::string path = dir + "/episodes.bin";
  const auto size = fs::file_size(path);
  for (uintmax_t at : {uintmax_t{3}, uintmax_t{50}, size / 3, size - 2}) {
    {
      std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(static_cast<std::streamoff>(at));
      char c;
      f.read(&c, 1);
      c = static_cast<char>(c ^ 0x5A);
      f.seekp(static_cast<std::streamoff>(at));
      f.write(&c, 1);
    }
    try {
      load_dataset(dir);
      ADD_FAILURE() << "corruption at byte " << at << " not detected";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("episodes.bin"), std::string::npos) << e.what();
    }
    save_dataset(dir, small_dataset());
  }
  fs::remove_all(dir);
}

TEST(EpisodeIo, MissingDirectoryAndInconsistentEpisodes) {
  EXPECT_THROW(load_dataset("/nonexistent/clasp/dataset"), Error);
  Dataset d = small_dataset();
  d.episodes[0].features.pop_back();  // (T+1) x dim no longer holds
  EXPECT_THROW(save_dataset(temp_dir("bad"), d), Error);
  d = small_dataset();
  d.episodes[1].actions.push_back({0, 0});
  EXPECT_THROW(save_dataset(temp_dir("bad2"), d), Error);
}

}  // namespace
}  // namespace clasp::sim
