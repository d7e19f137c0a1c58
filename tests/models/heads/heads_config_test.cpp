// The heads' configuration (models/heads/heads_config.h): defaults, round trips, bad keys and values.
#include "tests/models/heads/tiny_heads.h"

namespace clasp::heads {
using namespace clasp::caption;
using namespace clasp::experiments;
using namespace clasp::heads;
namespace {
TEST(HeadsConfig, ConfigRejectsUnknownKeysAndBadValues) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"lm", {{"dimm", 3}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"bogus", 1}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"lr", -1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"batch_size", "x"}}}}), Error);
  EXPECT_EQ(heads::HeadsConfig::from_json(nullptr).mapper.prefix_len, 10);  // null: the defaults
  const heads::HeadsConfig c = heads::HeadsConfig::from_json({{"mapper", {{"prefix_len", 7}}}});
  EXPECT_EQ(c.mapper.prefix_len, 7);
  const heads::HeadsConfig round = heads::HeadsConfig::from_json(c.to_json());
  EXPECT_EQ(round.to_json(), c.to_json());
}

TEST(HeadsConfig, ConfigPolicyAndCorpusOptions) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_batch", 0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_lr", -1e-3}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"dart_episodes", -1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"dart_noise", -0.5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"lm_corpus", "web"}}}}), Error);
  const heads::HeadsConfig c = heads::HeadsConfig::from_json(
      {{"train", {{"policy_batch", 512}, {"policy_lr", 2e-3}, {"dart_episodes", 7},
                  {"dart_noise", 0.4}, {"dart_seed", 9}, {"lm_corpus", "grammar"}}}});
  EXPECT_EQ(c.train.policy_batch, 512);
  EXPECT_EQ(c.train.dart_episodes, 7);
  EXPECT_EQ(c.train.lm_corpus, "grammar");
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).to_json(), c.to_json());
  // Files written before these keys existed load with the old behaviour.
  const heads::HeadsConfig old = heads::HeadsConfig::from_json({{"train", {{"lm_steps", 5}}}});
  EXPECT_EQ(old.train.lm_corpus, "train");
  EXPECT_EQ(old.train.dart_episodes, 0);
  EXPECT_EQ(old.train.policy_batch, 128);
  // z noise for the policy, the prior's fitting target and its standardisation.
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"policy_z_noise", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"prior_sample_z", 3}}}}), Error);
  EXPECT_EQ(old.train.policy_z_noise, 0.0);
  EXPECT_TRUE(old.train.prior_sample_z);
  EXPECT_FALSE(old.prior.standardise);
  const heads::HeadsConfig s5 = heads::HeadsConfig::from_json(
      {{"prior", {{"standardise", true}}},
       {"train", {{"policy_z_noise", 0.07}, {"prior_sample_z", false}}}});
  const heads::HeadsConfig s5back = heads::HeadsConfig::from_json(s5.to_json());
  EXPECT_TRUE(s5back.prior.standardise);
  EXPECT_FALSE(s5back.train.prior_sample_z);
  EXPECT_DOUBLE_EQ(s5back.train.policy_z_noise, 0.07);
  EXPECT_EQ(old.train.caption_text_share, 0.0);
  EXPECT_EQ(old.train.caption_text_corpus, "train");
  EXPECT_EQ(old.train.caption_noise, 0.0);
}

TEST(HeadsConfig, ConfigCaptionTextOptions) {
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_share", 1.5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_share", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_noise", -0.1}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_corpus", "web"}}}}), Error);
  const heads::HeadsConfig c = heads::HeadsConfig::from_json(
      {{"train", {{"caption_text_share", 0.5}, {"caption_text_corpus", "grammar"},
                  {"caption_noise", 0.05}}}});
  EXPECT_EQ(c.train.caption_text_share, 0.5);
  EXPECT_EQ(c.train.caption_text_corpus, "grammar");
  EXPECT_EQ(c.train.caption_noise, 0.05);
  EXPECT_FALSE(c.train.caption_text_shift);  // off unless asked for
  EXPECT_EQ(heads::HeadsConfig::from_json(c.to_json()).to_json(), c.to_json());
  EXPECT_TRUE(heads::HeadsConfig::from_json({{"train", {{"caption_text_shift", true}}}}).train.caption_text_shift);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"train", {{"caption_text_shift", 2.5}}}}), Error);
}

// The "caption" section: how the captioner orders its n-best. Absent (every older
// file) = the beam's order, and such heads write no section; on round-trips; bad keys -> Error.
TEST(HeadsConfig, ConfigCaptionRerankSection) {
  const heads::HeadsConfig old_style = heads::HeadsConfig::from_json(nlohmann::json::object());
  EXPECT_FALSE(old_style.caption.enabled);
  EXPECT_FALSE(old_style.to_json().contains("caption"));
  const heads::HeadsConfig c =
      heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"rerank_lm_weight", 0.25}}}});
  EXPECT_TRUE(c.caption.enabled);
  EXPECT_EQ(c.caption.lm_weight, 0.25);
  const heads::HeadsConfig back = heads::HeadsConfig::from_json(c.to_json());
  EXPECT_TRUE(back.caption.enabled);
  EXPECT_EQ(back.caption.lm_weight, 0.25);
  EXPECT_FALSE(heads::HeadsConfig::from_json({{"caption", {{"rerank", false}}}}).to_json().contains("caption"));
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"beam", 5}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", "yes"}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank_lm_weight", -1.0}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", 1}}), Error);
  // well_formed_first: written only when on, round-trips, needs re-ranking.
  EXPECT_FALSE(back.caption.well_formed_first);
  EXPECT_FALSE(back.to_json()["caption"].contains("well_formed_first"));
  const heads::HeadsConfig w = heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"well_formed_first", true}}}});
  EXPECT_TRUE(heads::HeadsConfig::from_json(w.to_json()).caption.well_formed_first);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"well_formed_first", true}}}}), Error);
  EXPECT_THROW(heads::HeadsConfig::from_json({{"caption", {{"rerank", true}, {"well_formed_first", 1}}}}), Error);
}

// The mapper on text embeddings too (caption_text_share): with the episodes' own instructions and
// with the grammar's sentences the caption loss falls; the grammar pairs are every grammar
// sentence with its text embedding; the paper's setting (share 0) ignores any text pairs given.

}  // namespace
}  // namespace clasp::heads
