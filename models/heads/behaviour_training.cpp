#include "models/heads/behaviour_training.h"

#include "models/heads/training_support.h"
#include "models/optim/adamw.h"
#include "models/policy/noisy_demos.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/state.h"

namespace clasp::heads {

using namespace internal;
void train_prior(Heads& h, bool sample, const std::vector<EncodedEpisode>& episodes,
                 TrainStats* stats, bool progress) {
  CLASP_CHECK(!episodes.empty(), "heads training: no episodes");
  const auto& t = h.config.train;
  Rng rng = Rng::stream(t.seed, 13);
  Tail tail;
  models::ParamList<float> p;
  h.prior.collect(p);
  const bool text = t.prior_z == "text";
  models::AdamW opt({.lr = t.lr, .weight_decay = 0.0, .clip_norm = 5.0});
  const Eigen::Index B = t.batch_size, D = episodes[0].z_b_mu.cols();
  if (h.config.prior.standardise) {  // from the embedding means the prior is fitted to
    models::MatF all(static_cast<Eigen::Index>(episodes.size()), D);
    for (size_t i = 0; i < episodes.size(); ++i)
      all.row(static_cast<Eigen::Index>(i)) = text ? episodes[i].z_l_mu : episodes[i].z_b_mu;
    h.prior.init_standardisation(all);
  }
  StageBar bar(progress, "prior", t.prior_steps);
  for (int s = 0; s < t.prior_steps; ++s) {
    models::MatF z(B, D), c(B, sim::kStateDim);
    for (Eigen::Index i = 0; i < B; ++i) {
      const auto& e = episodes[rng.below(episodes.size())];
      const bool noisy = sample && t.prior_sample_z;
      z.row(i) = text ? draw(e.z_l_mu, e.z_l_sigma, noisy, rng)
                      : draw(e.z_b_mu, e.z_b_sigma, noisy, rng);
      c.row(i) = e.s0;
    }
    models::zero_grads(p);
    tail.add(prior::nll_loss<float>(h.prior, z, c, nullptr));
    opt.step(p, lr_at(t.lr, s, t.prior_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->prior_nll = tail.mean_last();
    stats->prior_nll_first = tail.mean_first();
  }
}

void train_policy_head(Heads& h, bool sample, const std::vector<EncodedEpisode>& episodes,
                       TrainStats* stats, bool progress,
                       const std::vector<EncodedEpisode>& extra) {
  CLASP_CHECK(!episodes.empty(), "heads training: no episodes");
  const auto& t = h.config.train;
  const StepSampler steps(episodes, extra);
  CLASP_CHECK(steps.size() > 0, "heads training: no state-action pairs for the policy");
  Rng rng = Rng::stream(t.seed, 14);
  Tail tail;
  models::ParamList<float> p;
  h.policy.collect(p);
  const double lr = t.policy_lr > 0 ? t.policy_lr : t.lr;
  models::AdamW opt({.lr = lr, .weight_decay = 0.0, .clip_norm = 1.0});
  const Eigen::Index rows = t.policy_batch;
  const Eigen::Index D = episodes[0].z_l_mu.cols();
  StageBar bar(progress, "policy", t.policy_steps);
  for (int s = 0; s < t.policy_steps; ++s) {
    models::MatF z(rows, D), st_rows(rows, sim::kStateDim), act(rows, 2);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const auto [ep, step] = steps.draw(rng);
      const auto& e = *ep;
      draw_condition(e, t, sample, rng, z, r);
      st_rows.row(r) = e.states.row(step);
      act.row(r) = e.actions.row(step);
    }
    models::zero_grads(p);
    tail.add(policy::policy_loss<float>(h.policy, z, st_rows, act, nullptr));
    opt.step(p, lr_at(lr, s, t.policy_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->policy_loss = tail.mean_last();
    stats->policy_loss_first = tail.mean_first();
  }
}

void train_done_head(Heads& h, bool sample, const std::vector<EncodedEpisode>& episodes,
                     TrainStats* stats, bool progress, const std::vector<EncodedEpisode>& extra) {
  CLASP_CHECK(h.config.done.enabled, "heads training: these heads have no done head");
  const auto& t = h.config.train;
  // (state, done label) pairs drawn uniformly over both sets, as the policy's pairs.
  const StepSampler steps(episodes, extra);
  CLASP_CHECK(steps.size() > 0, "heads training: no states for the done head");
  for (const auto* e : steps.episodes())
    CLASP_CHECK(e->done.rows() == e->states.rows() && e->s0.cols() == sim::kStateDim,
                "heads training: the done head needs a start state and a done label per state");
  Rng rng = Rng::stream(t.seed, 15);
  Tail tail;
  models::ParamList<float> p;
  h.done.collect(p);
  const double lr = t.done_lr > 0 ? t.done_lr : t.lr;
  models::AdamW opt({.lr = lr, .weight_decay = 0.0, .clip_norm = 1.0});
  const Eigen::Index rows = t.done_batch, D = steps.episodes()[0]->z_l_mu.cols();
  StageBar bar(progress, "done", t.done_steps);
  for (int s = 0; s < t.done_steps; ++s) {
    models::MatF z(rows, D), s0(rows, sim::kStateDim), st(rows, sim::kStateDim), y(rows, 1);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const auto [ep, step] = steps.draw(rng);
      const auto& e = *ep;
      draw_condition(e, t, sample, rng, z, r);  // as the policy's
      s0.row(r) = e.s0;
      st.row(r) = e.states.row(step);
      y(r, 0) = e.done(step, 0);
    }
    models::zero_grads(p);
    tail.add(policy::done_loss<float>(h.done, z, s0, st, y, nullptr));
    opt.step(p, lr_at(lr, s, t.done_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->done_loss = tail.mean_last();
    stats->done_loss_first = tail.mean_first();
  }
}

std::vector<EncodedEpisode> prepare_noisy_episodes(const models::ClaspModel& model,
                                               const HeadsTrainConfig& t) {
  policy::NoisyDemoConfig nc;
  nc.episodes = static_cast<uint64_t>(t.dart_episodes);
  nc.seed = t.dart_seed;
  nc.noise = t.dart_noise;
  nc.extra_steps = t.dart_idle_steps;
  auto demos = policy::noisy_demonstrations(nc);
  std::vector<std::string> texts;
  for (const auto& d : demos) texts.push_back(d.instruction);
  const auto zl = model.encode_texts(texts);
  std::vector<EncodedEpisode> out;
  for (size_t i = 0; i < demos.size(); ++i) {
    EncodedEpisode a;
    a.z_l_mu = row_of(zl[i].mean);
    a.z_l_sigma = row_of(zl[i].sigma);
    a.states = std::move(demos[i].states);
    a.actions = std::move(demos[i].actions);
    a.done = std::move(demos[i].done);
    if (a.states.rows() > 0) a.s0 = a.states.topRows(1);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace clasp::heads
