// Helpers shared by the heads' training stages (caption_training, behaviour_training): not an
// interface of models/heads.
#pragma once

#include <algorithm>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "common/progress.h"
#include "common/rng.h"
#include "models/heads/heads_config.h"
#include "models/heads/training_data.h"
#include "models/optim/adamw.h"

namespace clasp::heads::internal {
inline models::MatF row_of(const std::vector<float>& v) {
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
inline models::MatF draw(const models::MatF& mu, const models::MatF& sigma, bool sample, Rng& rng) {
  if (!sample) return mu;
  models::MatF z = mu;
  for (Eigen::Index i = 0; i < z.size(); ++i)
    z.data()[i] += static_cast<float>(rng.normal()) * sigma.data()[i];
  return z;
}

// train.policy_z_noise: z + N(0, sd^2 I), scaled back to the length it had (beyond the paper).
inline void jitter(models::MatF& z, Eigen::Index row, double sd, Rng& rng) {
  if (sd <= 0) return;
  const float n = z.row(row).norm();
  for (Eigen::Index d = 0; d < z.cols(); ++d) z(row, d) += static_cast<float>(sd * rng.normal());
  const float m = z.row(row).norm();
  if (m > 0) z.row(row) *= n / m;
}

// Row `row` of `z`: the embedding a policy-side head (policy, done head) is conditioned on for
// one training pair. z_l, or with policy_z "text+behaviour" z_b half the time (the embeddings a
// behaviour prior samples; noise-injected episodes carry no z_b), then train.policy_z_noise.
inline void draw_condition(const EncodedEpisode& e, const HeadsTrainConfig& t, bool sample, Rng& rng,
                    models::MatF& z, Eigen::Index row) {
  const bool use_b = t.policy_z == "text+behaviour" && e.z_b_mu.size() > 0 && rng.bernoulli(0.5);
  z.row(row) = use_b ? draw(e.z_b_mu, e.z_b_sigma, sample, rng)
                     : draw(e.z_l_mu, e.z_l_sigma, sample && t.policy_sample_z, rng);
  jitter(z, row, t.policy_z_noise, rng);
}

// Cosine-decayed learning rate with a short warm-up.
inline double lr_at(double lr, int step, int total) {
  models::LrSchedule s;
  s.lr = lr;
  s.warmup = std::min(50, total / 10);
  s.total = std::max(total, 1);
  s.kind = models::DecayKind::kCosine;
  s.min_ratio = 0.05;
  return s.at(step);
}


// A progress bar for one stage (or nothing), updated every 20 steps.
struct StageBar {
  std::optional<ProgressBar> bar;
  int total = 0;
  StageBar(bool on, const char* label, int steps) : total(steps) {
    if (on && steps > 0) bar.emplace(label, static_cast<uint64_t>(steps));
  }
  void tick(int step, double value) {
    if (bar && ((step + 1) % 20 == 0 || step + 1 == total))
      bar->update(static_cast<uint64_t>(step + 1), clasp::detail::concat("loss ", value));
  }
  ~StageBar() {
    if (bar) bar->finish();
  }
};

// Every (episode, step) of two episode sets, drawn uniformly (episodes without steps skipped):
// first_[i] is the index of episode i's first step in the sets' concatenation.
class StepSampler {
 public:
  StepSampler(const std::vector<EncodedEpisode>& a, const std::vector<EncodedEpisode>& b) {
    for (const auto* set : {&a, &b})
      for (const auto& e : *set)
        if (e.states.rows() > 0) {
          all_.push_back(&e);
          first_.push_back(size_);
          size_ += static_cast<uint64_t>(e.states.rows());
        }
  }
  uint64_t size() const { return size_; }
  const std::vector<const EncodedEpisode*>& episodes() const { return all_; }
  /// One uniform draw (one rng.below call): the episode and the step within it.
  std::pair<const EncodedEpisode*, Eigen::Index> draw(Rng& rng) const {
    const uint64_t k = rng.below(size_);
    const size_t i =
        static_cast<size_t>(std::upper_bound(first_.begin(), first_.end(), k) - first_.begin()) - 1;
    return {all_[i], static_cast<Eigen::Index>(k - first_[i])};
  }

 private:
  std::vector<const EncodedEpisode*> all_;
  std::vector<uint64_t> first_;
  uint64_t size_ = 0;
};


}  // namespace clasp::heads::internal
