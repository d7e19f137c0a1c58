#include "models/caption/aux_train.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include <spdlog/spdlog.h>

#include "common/progress.h"
#include "models/optim/adamw.h"
#include "models/policy/noisy_demos.h"
#include "models/policy/rollout.h"
#include "models/train/episode_data.h"
#include "sim/instructions.h"
#include "sim/split.h"
#include "sim/state.h"

namespace clasp::caption {
namespace {

models::MatF row_of(const std::vector<float>& v) {
  models::MatF m(1, static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m(0, static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

// Mean of the last 100 values and the mean of the first 10, for the reported loss drop.
struct Tail {
  std::deque<double> last;
  std::vector<double> first;
  void add(double v) {
    if (first.size() < 10) first.push_back(v);
    last.push_back(v);
    if (last.size() > 100) last.pop_front();
  }
  double mean_last() const {
    double s = 0;
    for (double v : last) s += v;
    return last.empty() ? 0 : s / static_cast<double>(last.size());
  }
  double mean_first() const {
    double s = 0;
    for (double v : first) s += v;
    return first.empty() ? 0 : s / static_cast<double>(first.size());
  }
};

// One reparameterised sample per row: mu + eps * sigma (sigma ignored when `sample` is false).
models::MatF draw(const models::MatF& mu, const models::MatF& sigma, bool sample, Rng& rng) {
  if (!sample) return mu;
  models::MatF z = mu;
  for (Eigen::Index i = 0; i < z.size(); ++i)
    z.data()[i] += static_cast<float>(rng.normal()) * sigma.data()[i];
  return z;
}

// train.policy_z_noise: z + N(0, sd^2 I), scaled back to the length it had (beyond the paper).
void jitter(models::MatF& z, Eigen::Index row, double sd, Rng& rng) {
  if (sd <= 0) return;
  const float n = z.row(row).norm();
  for (Eigen::Index d = 0; d < z.cols(); ++d) z(row, d) += static_cast<float>(sd * rng.normal());
  const float m = z.row(row).norm();
  if (m > 0) z.row(row) *= n / m;
}

// Row `row` of `z`: the embedding a policy-side head (policy, done head) is conditioned on for
// one training pair. z_l, or with policy_z "text+behaviour" z_b half the time (the embeddings a
// behaviour prior samples; noise-injected episodes carry no z_b), then train.policy_z_noise.
void draw_condition(const AuxEpisode& e, const AuxTrainConfig& t, bool sample, Rng& rng,
                    models::MatF& z, Eigen::Index row) {
  const bool use_b = t.policy_z == "text+behaviour" && e.z_b_mu.size() > 0 && rng.bernoulli(0.5);
  z.row(row) = use_b ? draw(e.z_b_mu, e.z_b_sigma, sample, rng)
                     : draw(e.z_l_mu, e.z_l_sigma, sample && t.policy_sample_z, rng);
  jitter(z, row, t.policy_z_noise, rng);
}

// Cosine-decayed learning rate with a short warm-up.
double lr_at(const AuxTrainConfig& t, int step, int total) {
  models::LrSchedule s;
  s.lr = t.lr;
  s.warmup = std::min(50, total / 10);
  s.total = std::max(total, 1);
  s.kind = models::DecayKind::kCosine;
  s.min_ratio = 0.05;
  return s.at(step);
}

}  // namespace

std::vector<AuxEpisode> prepare_aux_episodes(const models::ClaspModel& model,
                                             const sim::Dataset& data) {
  std::vector<AuxEpisode> out;
  std::vector<std::string> texts;
  for (const auto& e : data.episodes) texts.push_back(e.instruction);
  const auto zb = models::encode_dataset_behaviours(model, data);
  const auto zl = model.encode_texts(texts);
  for (size_t i = 0; i < data.episodes.size(); ++i) {
    const auto& e = data.episodes[i];
    AuxEpisode a;
    a.z_b_mu = row_of(zb[i].mean);
    a.z_b_sigma = row_of(zb[i].sigma);
    a.z_l_mu = row_of(zl[i].mean);
    a.z_l_sigma = row_of(zl[i].sigma);
    a.caption = model.tokenizer().encode(e.instruction, false, false);
    a.label = e.label;
    a.s0.resize(1, sim::kStateDim);
    sim::state_vector(e.states.front(),
                      std::span<float>(a.s0.data(), static_cast<size_t>(sim::kStateDim)));
    policy::episode_pairs(e, a.states, a.actions);
    a.done = policy::episode_done_labels(e);
    out.push_back(std::move(a));
  }
  return out;
}

namespace {

// A progress bar for one stage (or nothing), updated every 20 steps.
struct StageBar {
  std::optional<ProgressBar> bar;
  int total = 0;
  StageBar(bool on, const char* label, int steps) : total(steps) {
    if (on && steps > 0) bar.emplace(label, static_cast<uint64_t>(steps));
  }
  void tick(int step, double value) {
    if (bar && ((step + 1) % 20 == 0 || step + 1 == total))
      bar->update(static_cast<uint64_t>(step + 1), detail::concat("loss ", value));
  }
  ~StageBar() {
    if (bar) bar->finish();
  }
};

// Every (episode, step) of two episode sets, drawn uniformly (episodes without steps skipped):
// first_[i] is the index of episode i's first step in the sets' concatenation.
class StepSampler {
 public:
  StepSampler(const std::vector<AuxEpisode>& a, const std::vector<AuxEpisode>& b) {
    for (const auto* set : {&a, &b})
      for (const auto& e : *set)
        if (e.states.rows() > 0) {
          all_.push_back(&e);
          first_.push_back(size_);
          size_ += static_cast<uint64_t>(e.states.rows());
        }
  }
  uint64_t size() const { return size_; }
  const std::vector<const AuxEpisode*>& episodes() const { return all_; }
  /// One uniform draw (one rng.below call): the episode and the step within it.
  std::pair<const AuxEpisode*, Eigen::Index> draw(Rng& rng) const {
    const uint64_t k = rng.below(size_);
    const size_t i =
        static_cast<size_t>(std::upper_bound(first_.begin(), first_.end(), k) - first_.begin()) - 1;
    return {all_[i], static_cast<Eigen::Index>(k - first_[i])};
  }

 private:
  std::vector<const AuxEpisode*> all_;
  std::vector<uint64_t> first_;
  uint64_t size_ = 0;
};

}  // namespace

GrammarPhrasings grammar_phrasings() {
  GrammarPhrasings out;
  for (const auto& label : sim::all_labels())
    for (auto& p : sim::all_phrasings(label))
      if (!sim::phrasing_held_out(p)) {
        out.sentences.push_back(std::move(p));
        out.labels.push_back(label);
      }
  return out;
}

std::vector<std::string> grammar_sentences() { return grammar_phrasings().sentences; }

std::vector<std::vector<int>> lm_corpus(const std::string& kind, const models::Tokenizer& tokenizer,
                                        const sim::Dataset& data) {
  std::vector<std::vector<int>> out;
  if (kind == "train") {
    for (const auto& e : data.episodes)
      for (const auto& p : e.phrasings) out.push_back(tokenizer.encode(p, false, false));
  } else if (kind == "grammar") {
    for (const auto& p : grammar_sentences()) out.push_back(tokenizer.encode(p, false, false));
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "LM corpus must be \"train\" or \"grammar\", got \"" + kind + "\"");
  }
  return out;
}

void pretrain_lm(AuxHeads& h, const std::vector<std::vector<int>>& corpus, AuxTrainStats* stats,
                 bool progress) {
  CLASP_CHECK(!corpus.empty(), "aux training: empty LM corpus");
  const auto& t = h.config.train;
  Rng rng = Rng::stream(t.seed, 11);
  Tail tail;
  models::ParamList<float> p;
  h.lm.collect(p);
  models::AdamW opt({.lr = t.lr, .weight_decay = 0.01, .clip_norm = 1.0});
  StageBar bar(progress, "lm", t.lm_steps);
  for (int s = 0; s < t.lm_steps; ++s) {
    std::vector<std::vector<int>> batch;
    for (int i = 0; i < t.batch_size; ++i) batch.push_back(corpus[rng.below(corpus.size())]);
    models::zero_grads(p);
    Rng drop = Rng::stream(t.seed, 1000000u + static_cast<uint64_t>(s));
    tail.add(lm_loss(h.lm, make_lm_batch(batch, 0), true, &drop));
    opt.step(p, lr_at(t, s, t.lm_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->lm_loss = tail.mean_last();
    stats->lm_loss_first = tail.mean_first();
  }
}

void train_prior(AuxHeads& h, bool sample, const std::vector<AuxEpisode>& episodes,
                 AuxTrainStats* stats, bool progress) {
  CLASP_CHECK(!episodes.empty(), "aux training: no episodes");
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
    opt.step(p, lr_at(t, s, t.prior_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->prior_nll = tail.mean_last();
    stats->prior_nll_first = tail.mean_first();
  }
}

std::string canonical_phrasing(const sim::SemanticLabel& label) {
  for (auto& p : sim::all_phrasings(label))
    if (!sim::phrasing_held_out(p)) return std::move(p);
  throw Error(ErrorCode::kInvalidArgument,
              "canonical phrasing: every phrasing of " + label.key() + " has a held-out word");
}

CaptionTargetFn caption_target_fn(const AuxTrainConfig& t, const models::Tokenizer& tokenizer) {
  if (t.caption_target == "instruction") return {};
  CLASP_CHECK(t.caption_target == "canonical", "aux training: unknown caption_target \"",
              t.caption_target, "\"");
  return [&tokenizer](const std::vector<int>& caption, const std::optional<sim::SemanticLabel>& label) {
    CLASP_CHECK(label.has_value(), "aux training: canonical caption target of '",
                tokenizer.decode(caption), "', which carries no label");
    return tokenizer.encode(canonical_phrasing(*label), false, false);
  };
}

void train_caption_head(AuxHeads& h, bool sample, const std::vector<AuxEpisode>& episodes,
                        AuxTrainStats* stats, bool progress, const std::vector<AuxEpisode>& texts,
                        const CaptionTargetFn& target) {
  CLASP_CHECK(!episodes.empty(), "aux training: no episodes");
  const auto& t = h.config.train;
  // The text side of the batches (train.caption_text_share): the given sentences, or else the
  // episodes' own instructions.
  const auto& text_side = texts.empty() ? episodes : texts;
  const bool with_text = t.caption_text_share > 0;
  CLASP_CHECK(!with_text || t.caption_text_corpus != "grammar" || !texts.empty(),
              "aux training: caption_text_corpus \"grammar\" needs its sentences "
              "(prepare_caption_texts)");
  if (with_text)
    for (const auto& e : text_side)
      CLASP_CHECK(e.z_l_mu.cols() == episodes[0].z_b_mu.cols() && !e.caption.empty(),
                  "aux training: caption_text_share > 0 needs a text embedding and a caption per "
                  "sentence");
  // The modality gap as the training episodes measure it (caption_text_shift): mean(z_b - z_l).
  const Eigen::Index width = episodes[0].z_b_mu.cols();
  Eigen::RowVectorXf gap = Eigen::RowVectorXf::Zero(width);
  if (with_text) {  // logged for every text-row run, applied with caption_text_shift
    for (const auto& e : episodes) {
      CLASP_CHECK(e.z_l_mu.cols() == width,
                  "aux training: caption_text_share > 0 needs the episodes' text embeddings");
      gap += e.z_b_mu.row(0) - e.z_l_mu.row(0);
    }
    gap /= static_cast<float>(episodes.size());
    double cos = 0, resid = 0;
    for (const auto& e : episodes) {
      const auto b = e.z_b_mu.row(0), l = e.z_l_mu.row(0);
      cos += b.dot(l) / std::max(b.norm() * l.norm(), 1e-12f);
      resid += (b - l - gap).squaredNorm();
    }
    spdlog::info("caption: modality gap on {} training episodes: mean cos(z_b, z_l) {:.3f}, "
                 "|mean(z_b - z_l)| {:.3f}, residual sd per dimension {:.4f}{}",
                 episodes.size(), cos / episodes.size(), gap.norm(),
                 std::sqrt(resid / (episodes.size() * width)),
                 t.caption_text_shift ? " (text rows shifted by the mean)" : "");
  }
  // The sentences the rows learn (`target`), mapped once.
  std::vector<std::vector<int>> episode_says, text_says;
  if (target) {
    for (const auto& e : episodes) episode_says.push_back(target(e.caption, e.label));
    if (with_text)
      for (const auto& x : text_side) text_says.push_back(target(x.caption, x.label));
  }
  Rng rng = Rng::stream(t.seed, 12);
  Rng extra = Rng::stream(t.seed, 16);  // text rows and noise: the paper's stream stays as it was
  Tail tail;
  models::ParamList<float> mp, lp;
  h.mapper.collect(mp);
  h.lm.collect(lp);
  models::AdamW opt({.lr = t.lr, .weight_decay = 0.01, .clip_norm = 1.0});
  const Eigen::Index B = t.batch_size, D = episodes[0].z_b_mu.cols();
  StageBar bar(progress, "caption", t.caption_steps);
  for (int s = 0; s < t.caption_steps; ++s) {
    models::MatF z(B, D);
    std::vector<std::vector<int>> caps;
    for (Eigen::Index i = 0; i < B; ++i) {
      const size_t ei = rng.below(episodes.size());
      const auto& e = episodes[ei];
      z.row(i) = draw(e.z_b_mu, e.z_b_sigma, sample, rng);
      caps.push_back(target ? episode_says[ei] : e.caption);
      if (with_text && extra.bernoulli(t.caption_text_share)) {
        const size_t xi = extra.below(text_side.size());
        const auto& x = text_side[xi];
        z.row(i) = draw(x.z_l_mu, x.z_l_sigma, sample, extra);
        if (t.caption_text_shift) {
          const float n = z.row(i).norm();
          z.row(i) += gap;
          z.row(i) *= n / std::max(z.row(i).norm(), 1e-12f);
        }
        caps.back() = target ? text_says[xi] : x.caption;
      }
      if (t.caption_noise > 0)
        for (Eigen::Index d = 0; d < D; ++d)
          z(i, d) += static_cast<float>(t.caption_noise * extra.normal());
    }
    models::zero_grads(mp);
    const double loss = caption_loss<float>(h.lm, h.mapper, z, caps, nullptr);
    models::zero_grads(lp);  // the decoder is frozen: its accumulated gradients are dropped
    tail.add(loss);
    opt.step(mp, lr_at(t, s, t.caption_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->caption_loss = tail.mean_last();
    stats->caption_loss_first = tail.mean_first();
  }
}

std::vector<AuxEpisode> prepare_caption_texts(const models::ClaspModel& model,
                                              const AuxTrainConfig& t) {
  if (t.caption_text_share <= 0 || t.caption_text_corpus != "grammar") return {};
  const auto [sentences, labels] = grammar_phrasings();
  const auto zl = model.encode_texts(sentences);
  std::vector<AuxEpisode> out(sentences.size());
  for (size_t i = 0; i < sentences.size(); ++i) {
    out[i].z_l_mu = row_of(zl[i].mean);
    out[i].z_l_sigma = row_of(zl[i].sigma);
    out[i].caption = model.tokenizer().encode(sentences[i], false, false);
    out[i].label = labels[i];
  }
  return out;
}

void train_policy_head(AuxHeads& h, bool sample, const std::vector<AuxEpisode>& episodes,
                       AuxTrainStats* stats, bool progress,
                       const std::vector<AuxEpisode>& extra) {
  CLASP_CHECK(!episodes.empty(), "aux training: no episodes");
  const auto& t = h.config.train;
  const StepSampler steps(episodes, extra);
  CLASP_CHECK(steps.size() > 0, "aux training: no state-action pairs for the policy");
  Rng rng = Rng::stream(t.seed, 14);
  Tail tail;
  models::ParamList<float> p;
  h.policy.collect(p);
  const double lr = t.policy_lr > 0 ? t.policy_lr : t.lr;
  models::AdamW opt({.lr = lr, .weight_decay = 0.0, .clip_norm = 1.0});
  AuxTrainConfig sched = t;
  sched.lr = lr;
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
    opt.step(p, lr_at(sched, s, t.policy_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->policy_loss = tail.mean_last();
    stats->policy_loss_first = tail.mean_first();
  }
}

void train_done_head(AuxHeads& h, bool sample, const std::vector<AuxEpisode>& episodes,
                     AuxTrainStats* stats, bool progress, const std::vector<AuxEpisode>& extra) {
  CLASP_CHECK(h.config.done.enabled, "aux training: these heads have no done head");
  const auto& t = h.config.train;
  // (state, done label) pairs drawn uniformly over both sets, as the policy's pairs.
  const StepSampler steps(episodes, extra);
  CLASP_CHECK(steps.size() > 0, "aux training: no states for the done head");
  for (const auto* e : steps.episodes())
    CLASP_CHECK(e->done.rows() == e->states.rows() && e->s0.cols() == sim::kStateDim,
                "aux training: the done head needs a start state and a done label per state");
  Rng rng = Rng::stream(t.seed, 15);
  Tail tail;
  models::ParamList<float> p;
  h.done.collect(p);
  const double lr = t.done_lr > 0 ? t.done_lr : t.lr;
  models::AdamW opt({.lr = lr, .weight_decay = 0.0, .clip_norm = 1.0});
  AuxTrainConfig sched = t;
  sched.lr = lr;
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
    opt.step(p, lr_at(sched, s, t.done_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->done_loss = tail.mean_last();
    stats->done_loss_first = tail.mean_first();
  }
}

std::vector<AuxEpisode> prepare_noisy_episodes(const models::ClaspModel& model,
                                               const AuxTrainConfig& t) {
  policy::NoisyDemoConfig nc;
  nc.episodes = static_cast<uint64_t>(t.dart_episodes);
  nc.seed = t.dart_seed;
  nc.noise = t.dart_noise;
  nc.extra_steps = t.dart_idle_steps;
  auto demos = policy::noisy_demonstrations(nc);
  std::vector<std::string> texts;
  for (const auto& d : demos) texts.push_back(d.instruction);
  const auto zl = model.encode_texts(texts);
  std::vector<AuxEpisode> out;
  for (size_t i = 0; i < demos.size(); ++i) {
    AuxEpisode a;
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

AuxHeads train_aux(const AuxConfig& config, const models::ClaspModel& model,
                   const std::vector<AuxEpisode>& episodes,
                   const std::vector<std::vector<int>>& corpus, AuxTrainStats* stats,
                   bool progress) {
  CLASP_CHECK(!episodes.empty(), "aux training: no episodes");
  const auto& t = config.train;
  AuxHeads h = AuxHeads::create(config, model.tokenizer().size(), model.embed_dim());
  const bool sample = model.distributional();
  AuxTrainStats st;
  pretrain_lm(h, corpus, &st, progress);                                      // 1. then frozen
  if (t.beta_caption > 0)  // 2. mapper only
    train_caption_head(h, sample, episodes, &st, progress, prepare_caption_texts(model, t),
                       caption_target_fn(t, model.tokenizer()));
  train_prior(h, sample, episodes, &st, progress);                            // 3.
  const bool done = config.done.enabled && t.done_steps > 0;
  // Noise-injected demonstrations when configured, for the policy and the done head.
  const auto noisy = (t.beta_policy > 0 || done) && t.dart_episodes > 0
                         ? prepare_noisy_episodes(model, t)
                         : std::vector<AuxEpisode>{};
  if (t.beta_policy > 0) train_policy_head(h, sample, episodes, &st, progress, noisy);  // 4.
  if (done) train_done_head(h, sample, episodes, &st, progress, noisy);                // 5.
  if (stats) *stats = st;
  return h;
}

void retrain_heads(AuxHeads& heads, const AuxConfig& config, const std::string& stage,
                   const models::ClaspModel& model, const std::vector<AuxEpisode>& episodes,
                   AuxTrainStats* stats, bool progress) {
  CLASP_CHECK(heads.config.mapper.z_dim == model.embed_dim(), "retraining heads: heads for width ",
              heads.config.mapper.z_dim, ", model width ", model.embed_dim());
  CLASP_CHECK(stage == "done" || stage == "prior" || stage == "policy",
              "retraining heads: stage must be \"done\", \"prior\" or \"policy\", got \"", stage,
              "\"");
  AuxConfig merged = heads.config;
  if (stage == "policy") {  // the policy and, when configured, the done head after it
    merged.policy = config.policy;
    merged.done = config.done;
    const AuxTrainConfig& c = config.train;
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
  // train_aux would; only that head is taken from them.
  AuxHeads fresh = AuxHeads::create(merged, merged.lm.vocab, model.embed_dim());
  heads.config = fresh.config;
  if (stage == "prior") {
    heads.prior = std::move(fresh.prior);
    train_prior(heads, model.distributional(), episodes, stats, progress);
    return;
  }
  const auto noisy = heads.config.train.dart_episodes > 0
                         ? prepare_noisy_episodes(model, heads.config.train)
                         : std::vector<AuxEpisode>{};
  if (stage == "policy") {
    heads.policy = std::move(fresh.policy);
    train_policy_head(heads, model.distributional(), episodes, stats, progress, noisy);
    if (!heads.config.done.enabled || heads.config.train.done_steps == 0) return;
  }
  heads.done = std::move(fresh.done);
  train_done_head(heads, model.distributional(), episodes, stats, progress, noisy);
}

}  // namespace clasp::caption
