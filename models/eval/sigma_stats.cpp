#include "models/eval/sigma_stats.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "common/rng.h"

namespace clasp::models {

namespace {
MatF means(const std::vector<GaussianEmbedding>& g) {
  const Eigen::Index n = static_cast<Eigen::Index>(g.size()), d = g[0].mean.size();
  MatF m(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k) m(i, k) = g[i].mean[k];
  return m;
}

MatF sigmas(const std::vector<GaussianEmbedding>& g) {
  const Eigen::Index n = static_cast<Eigen::Index>(g.size()), d = g[0].sigma.size();
  MatF m(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k) m(i, k) = g[i].sigma[k];
  return m;
}

// scores (queries, candidates) with query i's partner at column i.
TowerSigma tower(const MatF& sigma, const MatF& scores) {
  TowerSigma t;
  const Eigen::Index n = sigma.rows();
  const Eigen::VectorXd item_mean = sigma.cast<double>().rowwise().mean();
  const Eigen::VectorXd norm = sigma.cast<double>().rowwise().norm();
  t.sigma_mean = item_mean.mean();
  const double var = (item_mean.array() - t.sigma_mean).square().mean();
  t.sigma_item_cv = t.sigma_mean > 0 ? std::sqrt(var) / t.sigma_mean : 0;
  t.noise_norm_mean = norm.mean();
  t.noise_norm_min = norm.minCoeff();
  t.noise_norm_max = norm.maxCoeff();
  double hit = 0, miss = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index best = 0;
    scores.row(i).maxCoeff(&best);
    if (best == i) {
      hit += norm(i);
      ++t.hits;
    } else {
      miss += norm(i);
      ++t.misses;
    }
  }
  t.noise_norm_hit = t.hits ? hit / t.hits : 0;
  t.noise_norm_miss = t.misses ? miss / t.misses : 0;
  return t;
}
}  // namespace

SigmaStats sigma_stats(const SplitEmbeddings& e, double temperature, int samples, uint64_t seed) {
  const Eigen::Index n = static_cast<Eigen::Index>(e.text.size());
  CLASP_CHECK(n >= 2 && e.behaviour.size() == e.text.size(),
              "sigma statistics need at least 2 episodes with both embeddings (got ",
              e.text.size(), " texts, ", e.behaviour.size(), " behaviours)");
  CLASP_CHECK(temperature > 0, "sigma statistics: temperature must be positive, got ",
              temperature);
  CLASP_CHECK(samples >= 1, "sigma statistics: samples must be >= 1, got ", samples);
  const size_t width = e.text[0].mean.size();
  for (const auto* side : {&e.text, &e.behaviour})
    for (const GaussianEmbedding& g : *side)
      CLASP_CHECK(g.mean.size() == width && g.sigma.size() == width,
                  "sigma statistics: inconsistent embedding widths (", g.mean.size(), " / ",
                  g.sigma.size(), " vs ", width, ")");
  const MatF mt = means(e.text), mb = means(e.behaviour);
  const MatF st = sigmas(e.text), sb = sigmas(e.behaviour);
  const MatF ip = mt * mb.transpose();  // (text, behaviour)
  SigmaStats s;
  s.items = static_cast<int>(n);
  s.temperature = temperature;
  s.text = tower(st, ip);
  s.behaviour = tower(sb, ip.transpose());
  Rng rng(seed);
  double sum_sq = 0;
  for (int k = 0; k < samples; ++k) {
    MatF zt = mt, zb = mb;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index d = 0; d < mt.cols(); ++d) {
        zt(i, d) += static_cast<float>(rng.normal()) * st(i, d);
        zb(i, d) += static_cast<float>(rng.normal()) * sb(i, d);
      }
    sum_sq += (zt * zb.transpose() - ip).cast<double>().squaredNorm();
  }
  s.logit_noise_std = std::sqrt(sum_sq / (static_cast<double>(samples) * n * n)) / temperature;
  std::vector<double> margins;
  for (Eigen::Index i = 0; i < n; ++i) {
    float best_negative = -1e30f;
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) best_negative = std::max(best_negative, ip(i, j));
    margins.push_back((ip(i, i) - best_negative) / temperature);
  }
  std::nth_element(margins.begin(), margins.begin() + margins.size() / 2, margins.end());
  s.margin_median = margins[margins.size() / 2];
  return s;
}

nlohmann::json SigmaStats::to_json() const {
  auto t = [](const TowerSigma& x) {
    return nlohmann::json{{"sigma_mean", x.sigma_mean},
                          {"sigma_item_cv", x.sigma_item_cv},
                          {"noise_norm_mean", x.noise_norm_mean},
                          {"noise_norm_min", x.noise_norm_min},
                          {"noise_norm_max", x.noise_norm_max},
                          {"noise_norm_hit", x.noise_norm_hit},
                          {"noise_norm_miss", x.noise_norm_miss},
                          {"hits", x.hits},
                          {"misses", x.misses}};
  };
  return {{"items", items},
          {"temperature", temperature},
          {"text", t(text)},
          {"behaviour", t(behaviour)},
          {"logit_noise_std", logit_noise_std},
          {"margin_median", margin_median}};
}

}  // namespace clasp::models
