#include "index/gaussian.h"

#include <cmath>

#include "common/error.h"
#include "common/rng.h"

namespace clasp::index {

Score parse_score(std::string_view name) {
  if (name == "ip") return Score::kInnerProduct;
  if (name == "cosine") return Score::kCosine;
  if (name == "csd") return Score::kExpectedSqDist;
  if (name == "w2") return Score::kWasserstein2;
  if (name == "mc") return Score::kMatchProb;
  CLASP_CHECK(false, "unknown score '", name, "' (expected ip, cosine, csd, w2 or mc)");
  return Score::kInnerProduct;
}

const char* score_name(Score s) {
  switch (s) {
    case Score::kInnerProduct: return "ip";
    case Score::kCosine: return "cosine";
    case Score::kExpectedSqDist: return "csd";
    case Score::kWasserstein2: return "w2";
    case Score::kMatchProb: return "mc";
  }
  return "?";
}

void check_gaussian(const GaussianView& g, size_t dim, bool allow_no_sigma, const char* what) {
  CLASP_CHECK(g.mean.size() == dim, what, ": mean has dimension ", g.mean.size(), ", index has ", dim);
  for (size_t i = 0; i < dim; ++i)
    CLASP_CHECK(std::isfinite(g.mean[i]), what, ": mean[", i, "] is not finite (", g.mean[i], ")");
  if (g.sigma.empty() && allow_no_sigma) return;
  CLASP_CHECK(g.sigma.size() == dim, what, ": sigma has dimension ", g.sigma.size(), ", index has ", dim);
  for (size_t i = 0; i < dim; ++i)
    CLASP_CHECK(std::isfinite(g.sigma[i]) && g.sigma[i] >= 0.0f, what, ": sigma[", i,
                "] must be finite and >= 0 (", g.sigma[i], ")");
}

std::vector<float> draw_samples(const GaussianView& g, uint64_t stream_id, const MatchProbParams& mc) {
  const size_t d = g.dim();
  std::vector<float> z(static_cast<size_t>(mc.samples) * d);
  Rng rng = Rng::stream(mc.seed, stream_id);
  for (int j = 0; j < mc.samples; ++j)
    for (size_t i = 0; i < d; ++i) {
      const double s = g.sigma.empty() ? 0.0 : g.sigma[i];
      z[j * d + i] = static_cast<float>(g.mean[i] + s * rng.normal());
    }
  return z;
}

double match_prob_from_samples(const float* zq, const float* zx, size_t dim, const MatchProbParams& mc) {
  double total = 0.0;
  for (int a = 0; a < mc.samples; ++a)
    for (int b = 0; b < mc.samples; ++b) {
      double d2 = 0.0;
      for (size_t i = 0; i < dim; ++i) {
        const double t = double(zq[a * dim + i]) - zx[b * dim + i];
        d2 += t * t;
      }
      total += 1.0 / (1.0 + std::exp(-(mc.shift - mc.scale * std::sqrt(d2))));
    }
  return total / (double(mc.samples) * mc.samples);
}

double score_reference(Score s, const GaussianView& q, const GaussianView& x, uint64_t item_id,
                       const MatchProbParams& mc) {
  const size_t d = q.dim();
  CLASP_CHECK(x.dim() == d, "score_reference: dimensions differ (", d, " vs ", x.dim(), ")");
  auto sig = [](const GaussianView& g, size_t i) { return g.sigma.empty() ? 0.0 : double(g.sigma[i]); };
  double ip = 0, qq = 0, xx = 0, dm = 0, ds = 0, sq = 0, sx = 0;
  for (size_t i = 0; i < d; ++i) {
    const double a = q.mean[i], b = x.mean[i];
    ip += a * b;
    qq += a * a;
    xx += b * b;
    dm += (a - b) * (a - b);
    const double sa = sig(q, i), sb = sig(x, i);
    ds += (sa - sb) * (sa - sb);
    sq += sa * sa;
    sx += sb * sb;
  }
  switch (s) {
    case Score::kInnerProduct: return ip;
    case Score::kCosine: return (qq > 0 && xx > 0) ? ip / std::sqrt(qq * xx) : 0.0;
    case Score::kExpectedSqDist: return -(dm + sq + sx);
    case Score::kWasserstein2: return -(dm + ds);
    case Score::kMatchProb: {
      const auto zq = draw_samples(q, kQueryStream, mc);
      const auto zx = draw_samples(x, item_id, mc);
      return match_prob_from_samples(zq.data(), zx.data(), d, mc);
    }
  }
  return 0.0;
}

}  // namespace clasp::index
