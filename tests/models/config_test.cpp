// The model/training config: the shipped files parse, JSON round-trips, bad input is refused.
#include "models/config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace clasp::models {
namespace {

const std::string kConfigs = std::string(CLASP_SOURCE_DIR) + "/experiments/configs/";

TEST(ClaspConfig, ShippedConfigsParseAndRoundTrip) {
  for (const char* name : {"clasp-distributional", "clasp-deterministic", "clasp-paper"}) {
    const ClaspConfig c = ClaspConfig::load(kConfigs + name + ".json");
    const ClaspConfig back = ClaspConfig::from_json(c.to_json());
    EXPECT_EQ(back.to_json(), c.to_json()) << name;
  }
  EXPECT_TRUE(ClaspConfig::load(kConfigs + "clasp-distributional.json").distributional());
  EXPECT_FALSE(ClaspConfig::load(kConfigs + "clasp-deterministic.json").distributional());
}

TEST(ClaspConfig, BehaviourDeltasWidenTheInputRow) {
  ClaspConfig c;
  EXPECT_EQ(c.behaviour_row_width(42), 44);
  EXPECT_EQ(c.net_config(10, 42).behaviour.in_dim, 44);
  c = ClaspConfig::from_json({{"behaviour", {{"deltas", true}}}, {"train", {{"length_buckets", 8}}}});
  EXPECT_TRUE(c.behaviour_deltas);
  EXPECT_EQ(c.train.length_buckets, 8);
  EXPECT_EQ(c.behaviour_row_width(42), 86);
  EXPECT_EQ(c.net_config(10, 42).behaviour.in_dim, 86);
  EXPECT_TRUE(ClaspConfig::from_json(c.to_json()).behaviour_deltas);
}

TEST(ClaspConfig, EffectorRelativeUnkDropoutAndHardNegativesParseAndRoundTrip) {
  ClaspConfig c = ClaspConfig::from_json({{"behaviour", {{"deltas", true}, {"effector_relative", true}}},
                                          {"text", {{"unk_dropout", 0.1}}},
                                          {"train", {{"hard_negative_group", 8}, {"episodes", 80000}}}});
  EXPECT_TRUE(c.behaviour_effector_relative);
  EXPECT_EQ(c.behaviour_row_width(42), 2 * 42 + 16 + 2);  // + (x, y) - effector per block
  EXPECT_DOUBLE_EQ(c.text_unk_dropout, 0.1);
  EXPECT_EQ(c.train.hard_negative_group, 8);
  EXPECT_EQ(c.train.episodes, 80000);
  const ClaspConfig back = ClaspConfig::from_json(c.to_json());
  EXPECT_EQ(back.to_json(), c.to_json());
  // Defaults (what older model files hold) leave all three off.
  const ClaspConfig d = ClaspConfig::from_json(nlohmann::json::object());
  EXPECT_FALSE(d.behaviour_effector_relative);
  EXPECT_EQ(d.text_unk_dropout, 0.0);
  EXPECT_EQ(d.train.hard_negative_group, 0);
}

TEST(ClaspConfig, StrideAndBlockTokensParseWidenAndRoundTrip) {
  const ClaspConfig d = ClaspConfig::from_json(nlohmann::json::object());
  EXPECT_EQ(d.behaviour_stride, 1);  // what older model files hold
  EXPECT_FALSE(d.behaviour_block_tokens);
  const ClaspConfig c = ClaspConfig::from_json(
      {{"behaviour", {{"deltas", true}, {"stride", 4}, {"block_tokens", true}}}});
  EXPECT_EQ(c.behaviour_stride, 4);
  EXPECT_TRUE(c.behaviour_block_tokens);
  EXPECT_EQ(c.behaviour_step_width(42), 86);
  EXPECT_EQ(c.behaviour_row_width(42), 86 + ClaspConfig::kBlockTokenWidth);
  EXPECT_EQ(c.net_config(10, 42).behaviour.in_dim, 86 + ClaspConfig::kBlockTokenWidth);
  EXPECT_EQ(ClaspConfig::from_json(c.to_json()).to_json(), c.to_json());
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"stride", 0}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"stride", 65}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"stride", "4"}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"block_tokens", 2}}}}), Error);
  // Step rows without block columns: the blocks come only from the block tokens.
  EXPECT_EQ(d.behaviour_step_features, "all");
  const ClaspConfig e = ClaspConfig::from_json(
      {{"behaviour", {{"deltas", true}, {"block_tokens", true}, {"step_features", "effector"}}}});
  EXPECT_EQ(e.behaviour_step_width(42), 2 * 2 + 2);
  EXPECT_EQ(e.behaviour_row_width(42), 6 + ClaspConfig::kBlockTokenWidth);
  EXPECT_EQ(ClaspConfig::from_json(e.to_json()).to_json(), e.to_json());
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"step_features", "blocks"}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"step_features", "effector"}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"step_features", "effector"},
                                                      {"block_tokens", true},
                                                      {"effector_relative", true}}}}),
               Error);
}

TEST(ClaspConfig, BlockRelationsWidenTheBlockRowsAndNeedBlockTokens) {
  const ClaspConfig d = ClaspConfig::from_json(nlohmann::json::object());
  EXPECT_FALSE(d.behaviour_block_relations);
  // Left out at its default, so models trained without the option keep their bytes.
  EXPECT_FALSE(d.to_json()["behaviour"].contains("block_relations"));
  const ClaspConfig c = ClaspConfig::from_json(
      {{"behaviour", {{"deltas", true}, {"block_tokens", true}, {"block_relations", true}}}});
  EXPECT_TRUE(c.behaviour_block_relations);
  EXPECT_EQ(c.behaviour_row_width(42),
            86 + ClaspConfig::kBlockTokenWidth + ClaspConfig::kBlockRelationWidth);
  EXPECT_EQ(c.net_config(10, 42).behaviour.in_dim, c.behaviour_row_width(42));
  EXPECT_EQ(ClaspConfig::from_json(c.to_json()).to_json(), c.to_json());
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"block_relations", true}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"block_tokens", true},
                                                      {"block_relations", 1}}}}),
               Error);
}

TEST(ClaspConfig, SamplesParseReachTheNetAndRoundTrip) {
  const ClaspConfig def = ClaspConfig::from_json(nlohmann::json::object());
  EXPECT_EQ(def.samples, 1);
  // Left out at its default, so models trained without the option keep their bytes.
  EXPECT_FALSE(def.to_json()["loss"].contains("samples"));
  const ClaspConfig c = ClaspConfig::from_json({{"loss", {{"samples", 4}}}});
  EXPECT_EQ(c.samples, 4);
  EXPECT_EQ(c.net_config(10, 7).samples, 4);
  EXPECT_EQ(ClaspConfig::from_json(c.to_json()).samples, 4);
}

TEST(ClaspConfig, TextNegativesParseRoundTripAndAreBounded) {
  const ClaspConfig def = ClaspConfig::from_json(nlohmann::json::object());
  EXPECT_EQ(def.train.text_negatives, 0);
  EXPECT_FALSE(def.to_json()["train"].contains("text_negatives"));  // old models keep their bytes
  const ClaspConfig c = ClaspConfig::from_json({{"train", {{"text_negatives", 2}}}});
  EXPECT_EQ(c.train.text_negatives, 2);
  EXPECT_EQ(ClaspConfig::from_json(c.to_json()).train.text_negatives, 2);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"text_negatives", -1}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"text_negatives", 17}}}}), Error);
}

TEST(ClaspConfig, TextNegativesAfterParsesRoundTripsAndIsBounded) {
  EXPECT_FALSE(ClaspConfig{}.to_json()["train"].contains("text_negatives_after"));
  const ClaspConfig c = ClaspConfig::from_json(
      {{"train", {{"epochs", 12}, {"text_negatives", 2}, {"text_negatives_after", 6}}}});
  EXPECT_EQ(c.train.text_negatives_after, 6);
  EXPECT_EQ(ClaspConfig::from_json(c.to_json()).train.text_negatives_after, 6);
  // Not before the first epoch, not at or past the last, not without negatives to add.
  EXPECT_THROW(ClaspConfig::from_json(
                   {{"train", {{"text_negatives", 2}, {"text_negatives_after", -1}}}}),
               Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train",
                                        {{"epochs", 12},
                                         {"text_negatives", 2},
                                         {"text_negatives_after", 12}}}}),
               Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"epochs", 12}, {"text_negatives_after", 6}}}}),
               Error);
}

TEST(ClaspConfig, SigmaDetachParsesReachesBothHeadsAndRoundTrips) {
  const ClaspConfig def;
  EXPECT_FALSE(def.sigma_detach);
  // Written only when set, so older models keep their bytes.
  EXPECT_FALSE(def.to_json()["head"].contains("sigma_detach"));
  const ClaspConfig c = ClaspConfig::from_json({{"head", {{"sigma_detach", true}}}});
  EXPECT_TRUE(c.sigma_detach);
  EXPECT_TRUE(c.net_config(10, 7).text.head.sigma_detach);
  EXPECT_TRUE(c.net_config(10, 7).behaviour.head.sigma_detach);
  EXPECT_TRUE(ClaspConfig::from_json(c.to_json()).sigma_detach);
  EXPECT_THROW(ClaspConfig::from_json({{"head", {{"sigma_detach", "yes"}}}}), Error);
}

TEST(ClaspConfig, RefusesUnknownKeysAndBadValues) {
  EXPECT_THROW(ClaspConfig::from_json({{"loss", {{"samples", 0}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"loss", {{"samples", 65}}}}), Error);
  using nlohmann::json;
  EXPECT_THROW(ClaspConfig::from_json({{"bogus", 1}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"delta", true}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"deltas", "yes"}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"variant", "bayesian"}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"text", {{"d_model", 30}, {"heads", 4}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"length_buckets", -1}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"epochs", 0}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"text", {{"unk_dropout", 1.0}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"text", {{"unk_dropout", -0.5}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"hard_negative_group", -1}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"episodes", -5}}}}), Error);
  EXPECT_THROW(ClaspConfig::from_json({{"train", {{"hard_negative_group", 65}}}}), Error);
  EXPECT_THROW(
      ClaspConfig::from_json({{"train", {{"hard_negative_group", 8}, {"length_buckets", 2}}}}),
      Error);
  EXPECT_THROW(ClaspConfig::from_json({{"behaviour", {{"effector_relative", 1.5}}}}), Error);
  EXPECT_THROW(ClaspConfig::load(kConfigs + "missing.json"), Error);
}

}  // namespace
}  // namespace clasp::models
