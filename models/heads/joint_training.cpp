#include "models/heads/joint_training.h"

#include <Eigen/Core>
#include <chrono>
#include <fstream>
#include <numeric>
#include <omp.h>
#include <optional>

#include "common/progress.h"
#include "models/optim/adamw.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "models/train/text_negatives.h"

namespace clasp::heads {

namespace {

// What a joint step needs of one episode beyond the CLASP inputs.
struct JointEpisode {
  std::vector<std::vector<int>> captions;  // per phrasing (same order as PreparedEpisode)
  models::MatF states, actions;            // demonstration pairs for L_pi
};

// Runs `loss` (which accumulates into the gradients of `params`) so that its contribution is
// scaled by `weight`: the heads' losses take no weight, and the hook may run more than once.
template <typename F>
double weighted(const models::ParamList<float>& params, double weight, F&& loss) {
  std::vector<models::MatF> before;
  for (auto* p : params) before.push_back(p->grad);
  const double v = loss();
  const float w = static_cast<float>(weight);
  for (size_t i = 0; i < params.size(); ++i)
    params[i]->grad = before[i] + w * (params[i]->grad - before[i]);
  return v;
}

// The extra terms of one batch: b2 L_caption(z_b) + b3 L_pi(z_l).
struct BatchTerms {
  Heads* heads;
  const HeadsTrainConfig* t;
  const models::ParamList<float>* mapper_params;
  const models::ParamList<float>* policy_params;
  std::vector<std::vector<int>> captions;  // B
  models::MatF states, actions;            // (B * pairs, .)
  double caption = 0, policy = 0;          // unweighted, for the log

  double operator()(const models::MatF& zt, const models::MatF& zb, models::MatF& dzt,
                    models::MatF& dzb) {
    double total = 0;
    if (t->beta_caption > 0) {
      models::MatF dz;
      caption = weighted(*mapper_params, t->beta_caption, [&] {
        return caption::caption_loss<float>(heads->lm, heads->mapper, zb, captions, &dz);
      });
      dzb = dz * static_cast<float>(t->beta_caption);
      total += t->beta_caption * caption;
    }
    if (t->beta_policy > 0) {
      const Eigen::Index pairs = t->policy_pairs;
      models::MatF z(zt.rows() * pairs, zt.cols()), dz;
      for (Eigen::Index r = 0; r < z.rows(); ++r) z.row(r) = zt.row(r / pairs);
      policy = weighted(*policy_params, t->beta_policy, [&] {
        return policy::policy_loss<float>(heads->policy, z, states, actions, &dz);
      });
      for (Eigen::Index r = 0; r < z.rows(); ++r)
        dzt.row(r / pairs) += dz.row(r) * static_cast<float>(t->beta_policy);
      total += t->beta_policy * policy;
    }
    return total;
  }
};

void check_joint(const HeadsConfig& config, const sim::Dataset& data) {
  const HeadsTrainConfig& t = config.train;
  CLASP_CHECK(data.episodes.size() >= 2, "joint training needs at least 2 episodes");
  CLASP_CHECK(t.beta_align > 0 || t.beta_caption > 0 || t.beta_policy > 0,
              "joint training: every beta is 0, nothing to train");
  CLASP_CHECK(!config.done.enabled,
              "joint training: the done head is trained on a frozen encoder only "
              "(clasp-heads train); remove the \"done\" section");
}

// Each episode's captions (as `target` maps them; its instruction when it has no phrasings) and
// its demonstration pairs, lined up with `prepared`.
std::vector<JointEpisode> joint_episodes(const models::ClaspModel& model, const HeadsTrainConfig& t,
                                         const sim::Dataset& data,
                                         const std::vector<models::PreparedEpisode>& prepared) {
  std::vector<JointEpisode> extra(data.episodes.size());
  const CaptionTargetFn target = caption_target_fn(t, model.tokenizer());
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    const auto& e = data.episodes[i];
    for (const auto& p : e.phrasings) extra[i].captions.push_back(model.tokenizer().encode(p, false, false));
    if (extra[i].captions.empty())
      extra[i].captions.push_back(model.tokenizer().encode(e.instruction, false, false));
    if (target)
      for (auto& c : extra[i].captions) c = target(c, e.label);
    CLASP_CHECK(extra[i].captions.size() == prepared[i].phrasings.size(),
                "joint training: phrasings of episode ", e.id, " do not line up");
    policy::episode_pairs(e, extra[i].states, extra[i].actions);
  }
  return extra;
}

struct JointParams {
  models::ParamList<float> trained;        // what the optimiser steps
  models::ParamList<float> lm, mapper, policy;
};

// Only what some active term trains is optimised (AdamW's decay would move the rest): the text
// encoder by L_align or L_pi, the behaviour encoder by L_align or L_caption.
JointParams joint_params(Heads& h, models::ClaspModel& model, const HeadsTrainConfig& t) {
  JointParams jp;
  models::ParamList<float> net_params;
  h.mapper.collect(jp.mapper);
  h.policy.collect(jp.policy);
  model.net().collect(net_params);
  for (auto* p : net_params) {
    const bool text = p->name.rfind("text.", 0) == 0, behaviour = p->name.rfind("behaviour.", 0) == 0;
    if (text ? (t.beta_align > 0 || t.beta_policy > 0)
             : behaviour ? (t.beta_align > 0 || t.beta_caption > 0) : t.beta_align > 0)
      jp.trained.push_back(p);
  }
  if (t.beta_caption > 0) jp.trained.insert(jp.trained.end(), jp.mapper.begin(), jp.mapper.end());
  if (t.beta_policy > 0) jp.trained.insert(jp.trained.end(), jp.policy.begin(), jp.policy.end());
  h.lm.collect(jp.lm);  // frozen: its gradients are dropped every step
  return jp;
}

// Failed demonstrations are left out (as clasp-train does): their instruction does not describe
// what the behaviour did, so they would be mislabelled pairs for every term.
std::vector<size_t> successful_episodes(const sim::Dataset& data) {
  std::vector<size_t> kept;
  for (size_t i = 0; i < data.episodes.size(); ++i)
    if (data.episodes[i].success) kept.push_back(i);
  CLASP_CHECK(kept.size() >= 2, "joint training needs at least 2 successful episodes, got ",
              kept.size());
  return kept;
}

// What one step draws for its `batch_episodes` episodes: per episode a phrasing (with its
// caption), its near-miss negatives when `negatives` is set, and train.policy_pairs demonstration
// pairs, in that order from `rng`.
void fill_batch(const std::vector<models::PreparedEpisode>& prepared,
                const std::vector<JointEpisode>& extra, const size_t* batch_episodes, size_t bs,
                Eigen::Index pairs, const models::TextNegatives* negatives, int n_negatives,
                Rng& rng, Rng& negative_rng, models::ClaspBatch<float>& batch, BatchTerms& terms) {
  std::vector<const models::MatF*> steps;
  terms.states.resize(static_cast<Eigen::Index>(bs) * pairs, sim::kStateDim);
  terms.actions.resize(static_cast<Eigen::Index>(bs) * pairs, policy::kActionDim);
  for (size_t k = 0; k < bs; ++k) {
    const size_t i = batch_episodes[k];
    const size_t ph = rng.below(prepared[i].phrasings.size());
    batch.tokens.push_back(prepared[i].phrasings[ph]);
    terms.captions.push_back(extra[i].captions[ph]);
    if (negatives)
      negatives->draw(prepared[i].near_misses, n_negatives, negative_rng, batch.negative_tokens);
    steps.push_back(&prepared[i].steps);
    for (Eigen::Index p = 0; p < pairs; ++p) {
      const auto r = static_cast<Eigen::Index>(rng.below(static_cast<uint64_t>(extra[i].states.rows())));
      terms.states.row(static_cast<Eigen::Index>(k) * pairs + p) = extra[i].states.row(r);
      terms.actions.row(static_cast<Eigen::Index>(k) * pairs + p) = extra[i].actions.row(r);
    }
  }
  models::ClaspModel::pack_steps(steps, batch.steps, batch.layout);
}

// The bar after step `s` (from 0) of `epoch`: the epoch's running means.
void show_step(ProgressBar& bar, int epoch, int64_t steps_per_epoch, int64_t s,
               const JointEpoch& je) {
  const double n = static_cast<double>(s + 1);
  bar.update(static_cast<uint64_t>(epoch * steps_per_epoch + s + 1),
             detail::concat("epoch ", epoch + 1, " align ", je.align / n, " caption ",
                            je.caption / n, " policy ", je.policy / n));
}

// An epoch's step sums to means, and the epoch's line of the JSON-lines log.
void finish_epoch(JointEpoch& je, int64_t steps_per_epoch, std::ofstream& log) {
  const double n = static_cast<double>(std::max<int64_t>(steps_per_epoch, 1));
  je.total /= n;
  je.align /= n;
  je.caption /= n;
  je.policy /= n;
  if (log.is_open())
    log << nlohmann::json{{"epoch", je.epoch},     {"total", je.total},
                          {"align", je.align},     {"caption", je.caption},
                          {"policy", je.policy},   {"seconds", je.seconds}}
               .dump()
        << "\n"
        << std::flush;
}

}  // namespace

Heads train_joint(models::ClaspModel& model, const HeadsConfig& config, const sim::Dataset& data,
                     const JointRun& run, std::vector<JointEpoch>* epochs, TrainStats* stats) {
  const models::TrainConfig& tc = model.config().train;
  const HeadsTrainConfig& t = config.train;
  check_joint(config, data);
  Eigen::setNbThreads(tc.threads);
  omp_set_num_threads(tc.threads);
  Heads h = Heads::create(config, model.tokenizer().size(), model.embed_dim());
  TrainStats st;
  pretrain_lm(h, lm_corpus(t.lm_corpus, model.tokenizer(), data), &st, run.progress);

  const auto prepared = models::prepare_episodes(model, data);
  // Near-miss text negatives (train.text_negatives, docs/models.md) as the models trainer draws
  // them: from epoch train.text_negatives_after on, from a stream of their own.
  std::optional<models::TextNegatives> negatives;
  if (tc.text_negatives > 0) negatives.emplace(model);
  const std::vector<JointEpisode> extra = joint_episodes(model, t, data, prepared);
  JointParams jp = joint_params(h, model, t);
  models::AdamW opt({.lr = tc.lr, .weight_decay = tc.weight_decay, .clip_norm = tc.clip_norm});
  const std::vector<size_t> kept = successful_episodes(data);
  const size_t bs = std::min(static_cast<size_t>(tc.batch_size), kept.size());
  const int64_t steps_per_epoch = static_cast<int64_t>(kept.size() / bs);
  const models::LrSchedule sched{tc.lr, tc.warmup_steps, steps_per_epoch * tc.epochs,
                                 models::parse_decay(tc.decay), tc.min_lr_ratio};
  models::AuxLoss<float> aux;
  aux.align_weight = t.beta_align;
  std::ofstream log;
  if (!run.log_path.empty()) log.open(run.log_path, std::ios::trunc);
  std::optional<ProgressBar> bar;
  if (run.progress)
    bar.emplace("joint", static_cast<uint64_t>(std::max<int64_t>(steps_per_epoch * tc.epochs, 1)));
  JointEpoch last;
  for (int epoch = 0; epoch < tc.epochs; ++epoch) {
    Rng rng = Rng::stream(tc.seed ^ (t.seed * 0x9E3779B97F4A7C15ull), static_cast<uint64_t>(epoch));
    Rng negative_rng = models::TextNegatives::epoch_stream(tc.seed, epoch);
    const bool draw_negatives = negatives && epoch >= tc.text_negatives_after;
    std::vector<size_t> order = kept;
    rng.shuffle(order);
    JointEpoch je;
    je.epoch = epoch + 1;
    const auto t0 = std::chrono::steady_clock::now();
    for (int64_t s = 0; s < steps_per_epoch; ++s) {
      models::ClaspBatch<float> batch;
      BatchTerms terms{&h, &t, &jp.mapper, &jp.policy, {}, {}, {}};
      fill_batch(prepared, extra, order.data() + static_cast<size_t>(s) * bs, bs, t.policy_pairs,
                 draw_negatives ? &*negatives : nullptr, tc.text_negatives, rng, negative_rng,
                 batch, terms);
      aux.terms = std::ref(terms);
      models::zero_grads(jp.trained);
      const models::ClaspLosses l = model.net().compute(batch, rng.next_u64(), true, true, aux);
      models::zero_grads(jp.lm);
      opt.step(jp.trained, sched.at(opt.steps()));
      model.net().clamp_scale();
      je.total += l.total;
      je.align += l.clip;
      je.caption += terms.caption;
      je.policy += terms.policy;
      if (bar) show_step(*bar, epoch, steps_per_epoch, s, je);
    }
    je.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    finish_epoch(je, steps_per_epoch, log);
    if (epochs) epochs->push_back(je);
    if (epoch == 0) {
      st.caption_loss_first = je.caption;
      st.policy_loss_first = je.policy;
    }
    last = je;
  }
  if (bar) bar->finish();
  st.caption_loss = last.caption;
  st.policy_loss = last.policy;
  // 3. The prior on the final encoder's behaviour embeddings.
  train_prior(h, model.distributional(), encode_episodes(model, data), &st, run.progress);
  if (stats) *stats = st;
  return h;
}

}  // namespace clasp::heads
