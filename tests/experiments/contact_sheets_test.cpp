// experiments/contact_sheets: a sheet has two rendered frames per episode, at most `n` episodes,
// and nothing is written when there is nothing to show.
#include "experiments/contact_sheets.h"

#include <filesystem>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "sim/generate.h"

namespace clasp::experiments {
namespace {

namespace fs = std::filesystem;

class ContactSheets : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("contact_sheets_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    sim::GenerateConfig gc;
    gc.episodes = 3;
    gc.seed = 4;
    gc.max_steps = 30;
    data_ = sim::generate_dataset(gc, sim::make_true_state_features);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  sim::Dataset data_;
};

TEST_F(ContactSheets, CaptionSheetShowsAtMostNEpisodesAndNothingForNone) {
  CaptionEval ev;
  for (const auto& e : data_.episodes) {
    CaptionExample ex;
    ex.truth = ex.caption = e.instruction;
    ex.correct = true;
    ev.add(ex);
  }
  const std::string two = (dir_ / "two.png").string(), three = (dir_ / "three.png").string();
  caption_sheet(ev, data_, 2, "two", two);
  caption_sheet(ev, data_, 99, "three", three);
  const cv::Mat a = cv::imread(two), b = cv::imread(three);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a.cols, b.cols) << "4 frames a row either way";
  EXPECT_GT(b.rows, a.rows) << "6 frames need a second row, 4 do not";
  caption_sheet(ev, data_, 0, "none", (dir_ / "none.png").string());
  EXPECT_FALSE(fs::exists(dir_ / "none.png"));
}

TEST_F(ContactSheets, GenerationSheetRecordsOnlyTheFirstNEpisodes) {
  GenerationSheet empty(2);
  empty.write("nothing", (dir_ / "empty.png").string());
  EXPECT_FALSE(fs::exists(dir_ / "empty.png")) << "nothing recorded: nothing written";

  GenerationSheet one(1), all(3);
  auto r1 = one.recorder(), r3 = all.recorder();
  for (int i = 0; i < 3; ++i) {
    const auto& e = data_.episodes[static_cast<size_t>(i)];
    r1(i, e.instruction, e.states, true, i == 0);
    r3(i, e.instruction, e.states, true, i == 0);
    r3(i, e.instruction, {}, false, false);  // an episode without states is not shown
  }
  one.write("one", (dir_ / "one.png").string());
  all.write("all", (dir_ / "all.png").string());
  const cv::Mat a = cv::imread((dir_ / "one.png").string()), b = cv::imread((dir_ / "all.png").string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_GT(b.rows, a.rows) << "3 episodes = 6 frames, two rows; 1 episode = 2 frames, one row";
}

}  // namespace
}  // namespace clasp::experiments
