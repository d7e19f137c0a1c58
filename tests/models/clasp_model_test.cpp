// models/clasp_model: the model API: step rows (deltas, effector-relative columns, stride, block
// tokens and relations), save/load, text and behaviour encoding and the validation of their inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "models/eval/retrieval.h"
#include "models/train/trainer.h"
#include "sim/board.h"
#include "sim/generate.h"
#include "tests/models/small_model.h"

namespace clasp::models {
namespace {

using namespace test_small;

TEST(ClaspModelApi, DeltaRowsHoldTheChangeSinceTheFirstState) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  ClaspModel m = fresh(c);
  const sim::Episode& e = small_train().episodes[2];
  const int fd = e.feature_dim, T = e.num_steps();
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  ASSERT_EQ(rows.cols(), 2 * fd + 2);
  ASSERT_EQ(rows.rows(), T + 1);
  for (int t = 0; t <= T; ++t)
    for (int k = 0; k < fd; ++k) {
      const float f = e.features[static_cast<size_t>(t) * fd + k];
      ASSERT_EQ(rows(t, k), f);
      ASSERT_EQ(rows(t, fd + k), f - e.features[static_cast<size_t>(k)]);
    }
  EXPECT_EQ(rows(T, 2 * fd), 0.0f);  // the final state row has no action
  EXPECT_NEAR(rows(0, 2 * fd), e.actions[0].x / sim::kOracleMaxStep, 1e-6);
  const auto b = m.encode_behaviour(e.features, flat_actions(e), T);
  EXPECT_EQ(b.mean.size(), 16u);
}

TEST(ClaspModelApi, EffectorRelativeColumnsHoldEachVisibleBlockMinusTheEffector) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  c.behaviour_effector_relative = true;
  ClaspModel m = fresh(c);
  sim::Episode e = small_train().episodes[3];
  const int fd = e.feature_dim, T = e.num_steps();
  ASSERT_EQ(fd, sim::kStateDim);
  // Hide block 2 at step 1 (a block off the board reads 0 everywhere): its columns read 0.
  for (int k = 0; k < sim::kPerBlockDim; ++k)
    e.features[static_cast<size_t>(fd) + 2 * sim::kPerBlockDim + k] = 0.0f;
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  const int rel = 2 * fd, act = rel + 2 * sim::kNumBlocks;
  ASSERT_EQ(rows.cols(), act + 2);
  const int ex = sim::kNumBlocks * sim::kPerBlockDim;
  for (int t = 0; t <= T; ++t) {
    const float* f = e.features.data() + static_cast<size_t>(t) * fd;
    for (int i = 0; i < sim::kNumBlocks; ++i) {
      const float* b = f + i * sim::kPerBlockDim;
      const float vis = b[4];
      ASSERT_EQ(rows(t, rel + 2 * i), vis * (b[0] - f[ex])) << t << " " << i;
      ASSERT_EQ(rows(t, rel + 2 * i + 1), vis * (b[1] - f[ex + 1])) << t << " " << i;
    }
  }
  EXPECT_EQ(rows(1, rel + 4), 0.0f);
  EXPECT_EQ(rows(1, rel + 5), 0.0f);
  EXPECT_NEAR(rows(0, act), e.actions[0].x / sim::kOracleMaxStep, 1e-6);
  EXPECT_EQ(m.encode_behaviour(e.features, flat_actions(e), T).mean.size(), 16u);
  // Another per-step layout than the state vector cannot carry these columns.
  EXPECT_THROW(ClaspModel::create(c, m.tokenizer(), sim::kStateDim + 1, 1), Error);
}

TEST(ClaspModelApi, StrideKeepsEveryKthStepAndTheFinalStateWithNoActionLost) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  c.behaviour_stride = 3;
  ClaspModel m = fresh(c);
  const sim::Episode& e = small_train().episodes[4];
  const int fd = e.feature_dim, T = e.num_steps();
  ASSERT_GE(T, 4);
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  std::vector<int> kept;
  for (int t = 0; t <= T; t += 3) kept.push_back(t);
  if (kept.back() != T) kept.push_back(T);
  ASSERT_EQ(rows.rows(), static_cast<Eigen::Index>(kept.size()));
  ASSERT_EQ(rows.cols(), 2 * fd + 2);
  for (size_t i = 0; i < kept.size(); ++i) {
    const int t = kept[i];
    for (int k = 0; k < fd; ++k) {
      ASSERT_EQ(rows(i, k), e.features[static_cast<size_t>(t) * fd + k]) << t;
      ASSERT_EQ(rows(i, fd + k), e.features[static_cast<size_t>(t) * fd + k] - e.features[k]);
    }
    // Row i stands for the actions of steps [t, next kept step).
    double ax = 0;
    const int until = std::min(i + 1 < kept.size() ? kept[i + 1] : T + 1, T);
    for (int s = t; s < until; ++s) ax += e.actions[static_cast<size_t>(s)].x;
    EXPECT_NEAR(rows(i, 2 * fd), ax / sim::kOracleMaxStep, 1e-5) << t;
  }
  EXPECT_EQ(rows(rows.rows() - 1, 2 * fd + 1), 0.0f);  // the final state has no action
  double total = 0;
  for (const auto& a : e.actions) total += a.y;
  EXPECT_NEAR(rows.col(2 * fd + 1).cast<double>().sum(), total / sim::kOracleMaxStep, 1e-4);
  EXPECT_EQ(m.encode_behaviour(e.features, flat_actions(e), T).mean.size(), 16u);
  // Stride 1 is the plain layout, row for row; stride 3's row 1 is its step 3 (but for actions).
  c.behaviour_stride = 1;
  const MatF plain = fresh(c).step_rows(e.features, flat_actions(e), T);
  EXPECT_EQ(plain.rows(), T + 1);
  EXPECT_EQ(plain.row(3).head(2 * fd), rows.row(1).head(2 * fd));
  EXPECT_NEAR(plain(3, 2 * fd), e.actions[3].x / sim::kOracleMaxStep, 1e-6);
}

TEST(ClaspModelApi, BlockTokensDescribeEachBlocksStartEndAndIdentity) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  c.behaviour_block_tokens = true;
  ClaspModel m = fresh(c);
  const sim::Episode& e = small_train().episodes[5];
  const int fd = e.feature_dim, T = e.num_steps(), nb = sim::kNumBlocks;
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  const int c0 = 2 * fd + 2;
  ASSERT_EQ(rows.cols(), c0 + ClaspConfig::kBlockTokenWidth);
  ASSERT_EQ(rows.rows(), nb + T + 1);
  const float* first = e.features.data();
  const float* last = e.features.data() + static_cast<size_t>(T) * fd;
  for (int b = 0; b < nb; ++b) {
    const int o = b * sim::kPerBlockDim;
    EXPECT_EQ(rows.row(b).head(c0).squaredNorm(), 0.0f) << "block rows leave step columns 0";
    for (int k = 0; k < sim::kPerBlockDim; ++k) {
      EXPECT_EQ(rows(b, c0 + k), first[o + k]);
      EXPECT_EQ(rows(b, c0 + 5 + k), last[o + k]);
    }
    EXPECT_EQ(rows(b, c0 + 10), last[o] - first[o]);
    EXPECT_EQ(rows(b, c0 + 11), last[o + 1] - first[o + 1]);
    for (int j = 0; j < nb; ++j) EXPECT_EQ(rows(b, c0 + 12 + j), j == b ? 1.0f : 0.0f);
    EXPECT_EQ(rows(b, c0 + 12 + nb), 1.0f);
  }
  for (int t = 0; t <= T; ++t) {
    ASSERT_EQ(rows.row(nb + t).tail(ClaspConfig::kBlockTokenWidth).squaredNorm(), 0.0f);
    ASSERT_EQ(rows(nb + t, 0), e.features[static_cast<size_t>(t) * fd]);
  }
  EXPECT_EQ(m.encode_behaviour(e.features, flat_actions(e), T).mean.size(), 16u);
  EXPECT_THROW(ClaspModel::create(c, m.tokenizer(), sim::kStateDim + 1, 1), Error);
}

TEST(ClaspModelApi, BlockRelationsHoldEachBlocksOffsetToEveryOtherAtStartAndEnd) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  c.behaviour_block_tokens = true;
  ClaspModel plain = fresh(c);
  c.behaviour_block_relations = true;
  ClaspModel m = fresh(c);
  sim::Episode e = small_train().episodes[5];
  const int fd = e.feature_dim, T = e.num_steps(), nb = sim::kNumBlocks, pb = sim::kPerBlockDim;
  // Take block 2 off the board at the end: its offsets then read 0, both ways.
  float* last = e.features.data() + static_cast<size_t>(T) * fd;
  for (int k = 0; k < pb; ++k) last[2 * pb + k] = 0.0f;
  const float* first = e.features.data();
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  const MatF base = plain.step_rows(e.features, flat_actions(e), T);
  const int r0 = 2 * fd + 2 + ClaspConfig::kBlockTokenWidth;
  ASSERT_EQ(rows.cols(), r0 + ClaspConfig::kBlockRelationWidth);
  ASSERT_EQ(rows.rows(), base.rows());
  // The columns before the relations are the plain block-token layout, unchanged.
  EXPECT_EQ((rows.leftCols(base.cols()) - base).squaredNorm(), 0.0f);
  for (int b = 0; b < nb; ++b)
    for (int j = 0; j < nb; ++j)
      for (int k = 0; k < 2; ++k) {
        const float start = j == b ? 0.0f : first[b * pb + k] - first[j * pb + k];
        const bool gone = b == 2 || j == 2;
        const float end = j == b || gone ? 0.0f : last[b * pb + k] - last[j * pb + k];
        EXPECT_EQ(rows(b, r0 + 4 * j + k), start) << "block " << b << " to " << j;
        EXPECT_EQ(rows(b, r0 + 4 * j + 2 + k), end) << "block " << b << " to " << j;
      }
  EXPECT_NE(rows(0, r0 + 4 * 1 + 2), 0.0f);  // the fixture's blocks 0 and 1 do not coincide
  for (int t = 0; t <= T; ++t)
    ASSERT_EQ(rows.row(nb + t).tail(ClaspConfig::kBlockRelationWidth).squaredNorm(), 0.0f);
  EXPECT_EQ(m.encode_behaviour(e.features, flat_actions(e), T).mean.size(), 16u);
}

TEST(ClaspModelApi, EffectorStepFeaturesLeaveTheBlocksToTheBlockTokens) {
  ClaspConfig c = small_config("distributional", 1);
  c.behaviour_deltas = true;
  c.behaviour_block_tokens = true;
  c.behaviour_step_features = "effector";
  ClaspModel m = fresh(c);
  sim::Episode e = small_train().episodes[6];
  const int fd = e.feature_dim, T = e.num_steps(), nb = sim::kNumBlocks, ex = fd - 2;
  const MatF rows = m.step_rows(e.features, flat_actions(e), T);
  ASSERT_EQ(rows.cols(), 2 * 2 + 2 + ClaspConfig::kBlockTokenWidth);
  ASSERT_EQ(rows.rows(), nb + T + 1);
  for (int t = 0; t <= T; ++t)
    for (int k = 0; k < 2; ++k) {
      const float f = e.features[static_cast<size_t>(t) * fd + ex + k];
      ASSERT_EQ(rows(nb + t, k), f);
      ASSERT_EQ(rows(nb + t, 2 + k), f - e.features[static_cast<size_t>(ex + k)]);
    }
  EXPECT_NEAR(rows(nb, 4), e.actions[0].x / sim::kOracleMaxStep, 1e-6);
  EXPECT_EQ(rows(0, 6 + 12), 1.0f);  // block 0's one-hot, right after the step columns
  EXPECT_EQ(m.encode_behaviour(e.features, flat_actions(e), T).mean.size(), 16u);
  // A non-finite value is refused even where the row layout does not read it.
  e.features[static_cast<size_t>(fd) + 3] = std::nanf("");
  EXPECT_THROW(m.step_rows(e.features, flat_actions(e), T), Error);
}

TEST(ClaspModelApi, SaveLoadEncodeAndValidate) {
  ClaspModel m = fresh(small_config("distributional", 1));
  const std::string path = temp_dir() + "/api.model";
  m.save(path);
  const ClaspModel l = ClaspModel::load(path);
  EXPECT_EQ(l.embed_dim(), 16);
  EXPECT_EQ(l.feature_dim(), small_train().episodes[0].feature_dim);
  const auto t1 = m.encode_text("push the red moon to the blue cube");
  const auto t2 = l.encode_text("PUSH the red moon, to the blue cube!");
  ASSERT_EQ(t1.mean.size(), 16u);
  for (size_t i = 0; i < 16; ++i) {
    EXPECT_FLOAT_EQ(t1.mean[i], t2.mean[i]);
    EXPECT_GT(t2.sigma[i], 0.0f);
  }
  EXPECT_NO_THROW(l.encode_text("a wholly unknown sentence about zebras"));
  EXPECT_THROW(l.encode_text(" !? "), Error);

  const sim::Episode& e = small_train().episodes[0];
  const auto actions = flat_actions(e);
  const int T = e.num_steps();
  const auto b = l.encode_behaviour(e.features, actions, T);
  ASSERT_EQ(b.mean.size(), 16u);
  // Batched and single encodings agree (padding does not leak).
  const sim::Episode& e2 = small_train().episodes[1];
  const auto a2 = flat_actions(e2);
  const BehaviourInput ins[2] = {{e.features, actions, T}, {e2.features, a2, e2.num_steps()}};
  const auto both = l.encode_behaviours(ins);
  for (size_t i = 0; i < 16; ++i) EXPECT_NEAR(both[0].mean[i], b.mean[i], 1e-5);
  // T x feature_dim features (no final state) are accepted too.
  const std::span<const float> no_last(e.features.data(), static_cast<size_t>(T) * e.feature_dim);
  EXPECT_NO_THROW(l.encode_behaviour(no_last, actions, T));
  // Bad inputs.
  std::vector<float> nan_f = e.features;
  nan_f[3] = std::nanf("");
  EXPECT_THROW(l.encode_behaviour(nan_f, actions, T), Error);
  std::vector<float> inf_a = actions;
  inf_a[0] = INFINITY;
  EXPECT_THROW(l.encode_behaviour(e.features, inf_a, T), Error);
  EXPECT_THROW(l.encode_behaviour(e.features, actions, T - 1), Error);
  EXPECT_THROW(l.encode_behaviour({}, {}, 0), Error);
  const std::vector<float> wide(static_cast<size_t>(T + 1) * (e.feature_dim + 1), 0.0f);
  EXPECT_THROW(l.encode_behaviour(wide, actions, T), Error);
  EXPECT_THROW(ClaspModel::load(temp_dir() + "/missing.model"), Error);
}

}  // namespace
}  // namespace clasp::models
