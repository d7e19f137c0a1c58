#include "sim/dataset_tool.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/error.h"
#include "sim/board.h"
#include "sim/episode_io.h"
#include "sim/render_features.h"

namespace clasp::sim {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("clasp_sim_tool_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

int run_tool(const std::string& args) {
  const std::string cmd = std::string(CLASP_BINARY_DIR) + "/sim/clasp-sim " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(DatasetTool, BadFlagsAndPathsExitNonZero) {
  EXPECT_NE(run_tool(""), 0);
  EXPECT_NE(run_tool("frobnicate"), 0);
  EXPECT_NE(run_tool("generate --split test --episodes 3 --out /tmp/x"), 0);
  EXPECT_NE(run_tool("generate --split train --episodes 0 --out /tmp/x"), 0);
  EXPECT_NE(run_tool("generate --split train --episodes 3"), 0);
  EXPECT_NE(run_tool("stats --data /nonexistent/dataset"), 0);
  EXPECT_NE(run_tool("render --data /nonexistent/dataset --episode 0 --out /tmp/x"), 0);
  const std::string empty = temp_dir("empty");
  fs::create_directories(empty);
  EXPECT_NE(run_tool("stats --data " + empty), 0);  // a directory without episodes.bin
  fs::remove_all(empty);
}

TEST(DatasetTool, GenerateStatsRender) {
  const std::string dir = temp_dir("gen");
  ASSERT_EQ(run_tool("generate --split unseen --episodes 6 --seed 3 --threads 2 --out " + dir), 0);
  const Dataset d = load_dataset(dir);
  EXPECT_EQ(d.split, "unseen");
  EXPECT_EQ(d.episodes.size(), 6u);
  EXPECT_EQ(run_tool("stats --data " + dir), 0);
  std::ostringstream log;
  run_stats(dir, log);
  EXPECT_NE(log.str().find("6 episodes"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("successes whose pushed block ends off the board: 0"), std::string::npos) << log.str();
  EXPECT_NE(run_tool("render --data " + dir + " --episode 6 --out " + dir + "/clip"), 0);  // out of range
  if (have_renderer()) {
    ASSERT_EQ(run_tool("render --data " + dir + " --episode 2 --out " + dir + "/clip"), 0);
    EXPECT_GT(fs::file_size(dir + "/clip.mp4"), 1000u);
    EXPECT_GT(fs::file_size(dir + "/clip.png"), 1000u);
  }
  fs::remove_all(dir);
}

// A success whose pushed block ends past the board's edge is counted (the state vector reads that
// block as gone); a failure that pushes it off, or another block off, is not.
TEST(DatasetTool, StatsCountSuccessesThatEndWithThePushedBlockOffTheBoard) {
  const std::string dir = temp_dir("edge");
  ASSERT_EQ(run_tool("generate --split train --episodes 3 --seed 5 --threads 1 --out " + dir), 0);
  Dataset d = load_dataset(dir);
  ASSERT_EQ(d.episodes.size(), 3u);
  for (auto& e : d.episodes) e.success = true;
  auto push_off = [](Episode& e, int block) { e.states.back().blocks[block].position.y = kBoardYMin - 0.002; };
  push_off(d.episodes[0], d.episodes[0].label.block);
  push_off(d.episodes[1], d.episodes[1].label.block);
  d.episodes[1].success = false;
  push_off(d.episodes[2], (d.episodes[2].label.block + 1) % kNumBlocks);
  save_dataset(dir, d);
  std::ostringstream log;
  run_stats(dir, log);
  EXPECT_NE(log.str().find("successes whose pushed block ends off the board: 1\n"), std::string::npos) << log.str();
  fs::remove_all(dir);
}

// Pixels -> features: the frame encoder's output tracks the true state vector, and the same seed
// gives the same PNG bytes.
TEST(RenderedFeatures, TrackTheTrueStateAndAreDeterministic) {
  if (!have_renderer()) GTEST_SKIP() << "built without clasp_render";
  GenerateConfig cfg;
  cfg.episodes = 4;
  cfg.seed = 21;
  cfg.frames = true;
  cfg.threads = 2;
  const Dataset a = generate_dataset(cfg, make_rendered_features);
  const Dataset b = generate_dataset(cfg, make_rendered_features);
  double err = 0;
  int n = 0, visible_agree = 0, visible_total = 0;
  std::vector<float> truth(kStateDim);
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    const Episode& e = a.episodes[i];
    ASSERT_EQ(e.frames.size(), e.states.size());
    EXPECT_EQ(e.frames, b.episodes[i].frames) << "episode " << i;
    for (size_t t = 0; t < e.states.size(); ++t) {
      state_vector(e.states[t], truth);
      const float* f = e.features.data() + t * kStateDim;
      for (int k = 0; k < kNumBlocks; ++k) {
        const float* tv = truth.data() + k * kPerBlockDim;
        const float* fv = f + k * kPerBlockDim;
        ++visible_total;
        visible_agree += (tv[4] > 0.5f) == (fv[4] > 0.5f);
        if (tv[4] > 0.5f && fv[4] > 0.5f) {
          err += std::hypot(tv[0] - fv[0], tv[1] - fv[1]);
          ++n;
        }
      }
    }
  }
  ASSERT_GT(n, 0);
  // Normalised units: 0.02 is ~4.5 mm across the 0.45 m workspace axis.
  EXPECT_LT(err / n, 0.02);
  EXPECT_GT(double(visible_agree) / visible_total, 0.95);
}

}  // namespace
}  // namespace clasp::sim
