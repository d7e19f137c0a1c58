#include "models/heads/heads_training.h"

namespace clasp::heads {

Heads train_heads(const HeadsConfig& config, const models::ClaspModel& model,
                   const std::vector<EncodedEpisode>& episodes,
                   const std::vector<std::vector<int>>& corpus, TrainStats* stats,
                   bool progress) {
  CLASP_CHECK(!episodes.empty(), "heads training: no episodes");
  const auto& t = config.train;
  Heads h = Heads::create(config, model.tokenizer().size(), model.embed_dim());
  const bool sample = model.distributional();
  TrainStats st;
  pretrain_lm(h, corpus, &st, progress);                                      // 1. then frozen
  if (t.beta_caption > 0)  // 2. mapper only
    train_caption_head(h, sample, episodes, &st, progress, prepare_caption_texts(model, t),
                       caption_target_fn(t, model.tokenizer()));
  train_prior(h, sample, episodes, &st, progress);                            // 3.
  const bool done = config.done.enabled && t.done_steps > 0;
  // Noise-injected demonstrations when configured, for the policy and the done head.
  const auto noisy = (t.beta_policy > 0 || done) && t.dart_episodes > 0
                         ? prepare_noisy_episodes(model, t)
                         : std::vector<EncodedEpisode>{};
  if (t.beta_policy > 0) train_policy_head(h, sample, episodes, &st, progress, noisy);  // 4.
  if (done) train_done_head(h, sample, episodes, &st, progress, noisy);                // 5.
  if (stats) *stats = st;
  return h;
}

void retrain_heads(Heads& heads, const HeadsConfig& config, const std::string& stage,
                   const models::ClaspModel& model, const std::vector<EncodedEpisode>& episodes,
                   TrainStats* stats, bool progress) {
  CLASP_CHECK(heads.config.mapper.z_dim == model.embed_dim(), "retraining heads: heads for width ",
              heads.config.mapper.z_dim, ", model width ", model.embed_dim());
  CLASP_CHECK(stage == "done" || stage == "prior" || stage == "policy",
              "retraining heads: stage must be \"done\", \"prior\" or \"policy\", got \"", stage,
              "\"");
  HeadsConfig merged = heads.config;
  if (stage == "policy") {  // the policy and, when configured, the done head after it
    merged.policy = config.policy;
    merged.done = config.done;
    const HeadsTrainConfig& c = config.train;
    auto& t = merged.train;
    t.policy_steps = c.policy_steps;
    t.policy_batch = c.policy_batch;
    t.policy_lr = c.policy_lr;
    t.policy_sample_z = c.policy_sample_z;
    t.policy_z = c.policy_z;
    t.policy_z_noise = c.policy_z_noise;
    t.dart_episodes = c.dart_episodes;
    t.dart_noise = c.dart_noise;
    t.dart_seed = c.dart_seed;
    t.dart_idle_steps = c.dart_idle_steps;
    t.done_steps = c.done_steps;
    t.done_batch = c.done_batch;
    t.done_lr = c.done_lr;
  } else if (stage == "prior") {
    merged.prior = config.prior;
    merged.train.prior_steps = config.train.prior_steps;
    merged.train.prior_z = config.train.prior_z;
    merged.train.prior_sample_z = config.train.prior_sample_z;
    merged.prior_draw = config.prior_draw;
    merged.prior_rollout = config.prior_rollout;
  } else {
    CLASP_CHECK(config.done.enabled && config.train.done_steps > 0,
                "retraining the done head needs a \"done\" section and train.done_steps > 0");
    merged.done = config.done;
    merged.train.done_steps = config.train.done_steps;
    merged.train.done_batch = config.train.done_batch;
    merged.train.done_lr = config.train.done_lr;
  }
  // Fresh heads of the merged config draw the new head's initial parameters exactly as
  // train_heads would; only that head is taken from them.
  Heads fresh = Heads::create(merged, merged.lm.vocab, model.embed_dim());
  heads.config = fresh.config;
  if (stage == "prior") {
    heads.prior = std::move(fresh.prior);
    train_prior(heads, model.distributional(), episodes, stats, progress);
    return;
  }
  const auto noisy = heads.config.train.dart_episodes > 0
                         ? prepare_noisy_episodes(model, heads.config.train)
                         : std::vector<EncodedEpisode>{};
  if (stage == "policy") {
    heads.policy = std::move(fresh.policy);
    train_policy_head(heads, model.distributional(), episodes, stats, progress, noisy);
    if (!heads.config.done.enabled || heads.config.train.done_steps == 0) return;
  }
  heads.done = std::move(fresh.done);
  train_done_head(heads, model.distributional(), episodes, stats, progress, noisy);
}

}  // namespace clasp::heads
