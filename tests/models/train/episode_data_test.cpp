// train/episode_data: episodes turned into model inputs once: step rows, token ids, labels; failed
// demonstrations left out on request.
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

TEST(Train, SuccessfulOnlyLeavesOutFailedDemonstrations) {
  sim::Dataset d = small_train();
  d.episodes[0].success = false;
  d.episodes[5].success = false;
  ClaspModel m = fresh(small_config("deterministic", 1));
  EXPECT_EQ(prepare_episodes(m, d).size(), d.episodes.size());
  size_t failed = 0;
  for (const auto& e : d.episodes) failed += !e.success;
  EXPECT_EQ(prepare_episodes(m, d, true).size(), d.episodes.size() - failed);
}

TEST(EpisodeData, FlatActionsAndPreparedRowsFollowTheEpisode) {
  const sim::Dataset& d = small_train();
  const sim::Episode& e = d.episodes[1];
  const auto a = flat_actions(e);
  ASSERT_EQ(a.size(), 2 * e.actions.size());
  for (size_t t = 0; t < e.actions.size(); ++t) {
    EXPECT_EQ(a[2 * t], static_cast<float>(e.actions[t].x));
    EXPECT_EQ(a[2 * t + 1], static_cast<float>(e.actions[t].y));
  }
  ClaspModel m = fresh(small_config("deterministic", 1));
  const auto prepared = prepare_episodes(m, d);
  const PreparedEpisode& p = prepared[1];
  EXPECT_EQ(p.steps.rows(), e.num_steps() + 1);
  EXPECT_EQ(p.instruction, e.instruction);
  EXPECT_EQ(p.label, e.label);
  EXPECT_EQ(p.phrasings.size(), e.phrasings.size());
  EXPECT_TRUE(p.near_misses.empty());  // no text negatives configured
  EXPECT_EQ(p.steps, m.step_rows(e.features, a, e.num_steps()));
  // The corpus holds every phrasing of every episode.
  const auto corpus = all_phrasings(d);
  for (const auto& ph : e.phrasings) EXPECT_NE(std::find(corpus.begin(), corpus.end(), ph), corpus.end()) << ph;
}

TEST(EpisodeData, WrongFeatureWidthIsRefused) {
  sim::Dataset d = small_train();
  d.episodes.resize(3);
  d.episodes[2].feature_dim += 1;
  ClaspModel m = fresh(small_config("deterministic", 1));
  EXPECT_THROW(prepare_episodes(m, d), Error);
  EXPECT_THROW(encode_dataset_behaviours(m, d), Error);
  d.episodes.resize(2);
  EXPECT_EQ(encode_dataset_behaviours(m, d).size(), 2u);
}

}  // namespace
}  // namespace clasp::models
