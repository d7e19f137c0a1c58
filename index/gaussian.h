// A diagonal Gaussian embedding (mean + per-dimension sigma) as a non-owning view, and the scores
// between two such distributions that the index ranks by. Every score is "higher is better":
// distances are returned negated so one top-k machinery serves all of them.
//
//   kInnerProduct   <mu_q, mu_x>
//   kCosine         <mu_q, mu_x> / (|mu_q| |mu_x|)
//   kExpectedSqDist -E||z_q - z_x||^2 = -(||mu_q-mu_x||^2 + sum sigma_q^2 + sum sigma_x^2)
//                   (PCME++ closed-form sampled distance, "CSD")
//   kWasserstein2   -W2^2 = -(||mu_q-mu_x||^2 + ||sigma_q-sigma_x||^2) for diagonal Gaussians
//   kMatchProb      (1/J^2) sum_{a,b} sigmoid(shift - scale * ||z_qa - z_xb||), z = mu + sigma*eps,
//                   with J seeded samples per side (PCME-style Monte Carlo match probability)
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace clasp::index {

/// Non-owning view of one diagonal Gaussian: mean and sigma, both of length dim.
struct GaussianView {
  std::span<const float> mean;
  std::span<const float> sigma;  // standard deviations, >= 0; may be empty for mean-only scores
  size_t dim() const { return mean.size(); }
};

/// An owning diagonal Gaussian.
struct Gaussian {
  std::vector<float> mean;
  std::vector<float> sigma;
  GaussianView view() const { return {mean, sigma}; }
};

/// The score a query ranks by; all are higher-is-better (distances negated).
enum class Score : uint8_t {
  kInnerProduct = 0,
  kCosine = 1,
  kExpectedSqDist = 2,
  kWasserstein2 = 3,
  kMatchProb = 4,
};

/// "ip", "cosine", "csd", "w2", "mc"; throws kInvalidArgument for anything else.
Score parse_score(std::string_view name);
/// The short name parse_score accepts.
const char* score_name(Score s);

/// Monte Carlo settings for kMatchProb; samples are reproducible from (seed, item id).
struct MatchProbParams {
  int samples = 7;        // J per side; cost is J^2 distance evaluations of length dim
  float scale = 5.0f;     // sigmoid slope on the Euclidean distance (PCME's a)
  float shift = 5.0f;     // sigmoid offset (PCME's b)
  uint64_t seed = 0x5eed;
};

/// Throws kInvalidArgument unless mean/sigma are finite, sigma >= 0, and both have length dim
/// (sigma may be empty only when allow_no_sigma). `what` names the input in the message.
void check_gaussian(const GaussianView& g, size_t dim, bool allow_no_sigma, const char* what);

/// The reference score between two Gaussians, computed in double precision (the oracle's oracle).
double score_reference(Score s, const GaussianView& q, const GaussianView& x, uint64_t item_id,
                       const MatchProbParams& mc = {});

/// J samples z = mu + sigma*eps for the item with `stream_id`, row-major (J, dim), in float.
/// The query side uses stream_id = kQueryStream.
std::vector<float> draw_samples(const GaussianView& g, uint64_t stream_id, const MatchProbParams& mc);
inline constexpr uint64_t kQueryStream = ~0ull;

/// kMatchProb from pre-drawn samples: zq (J, dim), zx (J, dim).
double match_prob_from_samples(const float* zq, const float* zx, size_t dim, const MatchProbParams& mc);

}  // namespace clasp::index
