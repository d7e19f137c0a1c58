// Training on a small seeded dataset generated in-process: the loss falls, a run is deterministic
// for a seed and thread count, and a resumed run equals an uninterrupted one.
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

TEST(Train, LossFallsBothVariants) {
  for (const char* variant : {"distributional", "deterministic"}) {
    ClaspModel m = fresh(small_config(variant, 15));
    const auto data = prepare_episodes(m, small_train());
    TrainRun run;
    run.progress = false;
    const auto stats = train_clasp(m, data, nullptr, run);
    ASSERT_EQ(stats.size(), 15u);
    EXPECT_LT(stats.back().loss, 0.8 * stats.front().loss) << variant;
    // The trained model ranks its own training pairs well above chance (1/16 at gallery 16).
    RetrievalOptions o;
    o.gallery = 16;
    o.galleries = 20;
    const auto r = evaluate_retrieval(embed_split(m, small_train()), o);
    EXPECT_GT(r.text_to_behaviour_semantic.r1, 100.0 / 16) << variant;
  }
}

TEST(Train, DeterministicAndResumable) {
  // Plain batches, and length-bucketed batches over delta-augmented behaviour rows.
  for (const bool bucketed : {false, true}) {
    ClaspConfig c = small_config("distributional", 3);
    c.behaviour_deltas = bucketed;
    c.train.length_buckets = bucketed ? 2 : 0;
    const std::string dir = temp_dir();
    ClaspModel a = fresh(c), b = fresh(c);
    const auto data = prepare_episodes(a, small_train());
    TrainRun run;
    run.progress = false;
    const auto stats = train_clasp(a, data, nullptr, run);
    train_clasp(b, data, nullptr, run);
    EXPECT_EQ(flat_params(a), flat_params(b));
    for (const auto& s : stats) EXPECT_TRUE(s.fill > 0.0 && s.fill <= 1.0) << s.fill;

    // 1 epoch, save, reload, 2 more: equals the 3-epoch run.
    ClaspModel part = fresh(c);
    TrainRun first = run;
    first.out_path = dir + "/part.model";
    first.stop_after_epochs = 1;
    train_clasp(part, data, nullptr, first);
    ClaspModel resumed = ClaspModel::load(first.out_path);
    resumed.restore_moments(first.out_path);
    EXPECT_EQ(resumed.train_state().value("epoch", 0), 1);
    EXPECT_EQ(resumed.config().behaviour_deltas, bucketed);
    train_clasp(resumed, data, nullptr, run);
    EXPECT_EQ(flat_params(resumed), flat_params(a)) << "bucketed " << bucketed;
  }
}

// Near-miss text negatives (train.text_negatives): the run is deterministic, trains other weights
// than the plain run (the negatives reach the encoders) and leaves the plain run's random stream
// alone; a model asking for them refuses episodes prepared without their near misses.
TEST(Train, TextNegativesAreDeterministicAndReachTheEncoders) {
  ClaspConfig c = small_config("distributional", 2);
  ClaspConfig cn = c;
  cn.train.text_negatives = 2;
  ClaspModel plain = fresh(c), a = fresh(cn), b = fresh(cn);
  const auto data = prepare_episodes(a, small_train(), true);
  ASSERT_FALSE(data.front().near_misses.empty());
  TrainRun run;
  run.progress = false;
  const auto sa = train_clasp(a, data, nullptr, run);
  train_clasp(b, data, nullptr, run);
  EXPECT_EQ(flat_params(a), flat_params(b));
  EXPECT_TRUE(std::isfinite(sa.back().loss));
  train_clasp(plain, prepare_episodes(plain, small_train(), true), nullptr, run);
  EXPECT_NE(flat_params(plain), flat_params(a));
  // The near misses are ignored by a plain model's run: it equals a run on episodes without them.
  ClaspModel plain2 = fresh(c);
  train_clasp(plain2, data, nullptr, run);
  EXPECT_EQ(flat_params(plain2), flat_params(plain));

  ClaspModel asks = fresh(cn);
  EXPECT_THROW(train_clasp(asks, prepare_episodes(plain, small_train(), true), nullptr, run), Error);
}

// train.text_negatives_after N: the first N epochs are the plain run's, bit for bit; the near
// misses join after them, so the run ends away from both the plain one and the one that had them
// from the first epoch.
TEST(Train, TextNegativesJoinAfterTheirEpochs) {
  ClaspConfig c = small_config("distributional", 2);
  ClaspConfig from_start = c, after = c;
  from_start.train.text_negatives = after.train.text_negatives = 2;
  after.train.text_negatives_after = 1;
  ClaspModel plain = fresh(c), early = fresh(from_start), late = fresh(after);
  const auto data = prepare_episodes(late, small_train(), true);
  TrainRun one;
  one.progress = false;
  one.stop_after_epochs = 1;
  ClaspModel plain1 = fresh(c), late1 = fresh(after);
  train_clasp(plain1, data, nullptr, one);
  train_clasp(late1, data, nullptr, one);
  EXPECT_EQ(flat_params(late1), flat_params(plain1));
  TrainRun all;
  all.progress = false;
  train_clasp(plain, data, nullptr, all);
  train_clasp(early, data, nullptr, all);
  train_clasp(late, data, nullptr, all);
  EXPECT_NE(flat_params(late), flat_params(plain));
  EXPECT_NE(flat_params(late), flat_params(early));
}

TEST(Train, LengthBucketsPadLess) {
  // Batches cut from length-sorted runs pad less than plain shuffled ones: the episodes' lengths
  // differ (the families take from a handful to dozens of steps).
  double fill[2];
  for (const int buckets : {0, 4}) {
    ClaspConfig c = small_config("deterministic", 1);
    c.train.length_buckets = buckets;
    ClaspModel m = fresh(c);
    TrainRun run;
    run.progress = false;
    fill[buckets ? 1 : 0] = train_clasp(m, prepare_episodes(m, small_train()), nullptr, run)[0].fill;
  }
  EXPECT_GT(fill[1], fill[0]);
}
}  // namespace
}  // namespace clasp::models
