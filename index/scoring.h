// How each Score reduces to an inner product over stored rows (vector_store.h), shared by the
// exact and graph indexes. For a query q and row x:
//   key(x) = dot(q', x') * scale(x) + bias(x)       (the ranking key, higher is better)
//   score  = key * key_mul + key_add                (the reported score; a per-query affine map)
//   ip      q' = mu_q,           x' = mu_x,          scale 1,          bias 0
//   cosine  q' = mu_q,           x' = mu_x,          scale 1/|mu_x|,   bias 0,   key_mul 1/|mu_q|
//   csd     q' = mu_q,           x' = mu_x,          scale 2,  bias -(|mu_x|^2+|s_x|^2),
//           key_add -(|mu_q|^2+|s_q|^2)
//   w2      q' = [mu_q | s_q],   x' = [mu_x | s_x],  same scale, bias and key_add as csd
//           (the dot is taken over the mean and the sigma matrices and summed)
//   mc      ranked by csd, then the best candidates are re-scored by Monte Carlo.
// The per-query terms never change the order, so the scan only computes keys.
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include "index/index.h"
#include "index/vector_store.h"

namespace clasp::index {

struct QueryPlan {
  enum class Key { kPlain, kInvNorm, kBiased };
  Key key = Key::kPlain;
  bool with_sigma = false;  // W2: the dot also covers the sigma halves
  float key_mul = 1.0f, key_add = 0.0f;

  /// The plan for score s (kMatchProb plans its csd pre-ranking).
  static QueryPlan make(Score s, size_t padded_dim) {
    QueryPlan p;
    switch (s) {
      case Score::kInnerProduct: p.key = Key::kPlain; break;
      case Score::kCosine: p.key = Key::kInvNorm; break;
      case Score::kExpectedSqDist:
      case Score::kMatchProb: p.key = Key::kBiased; break;
      case Score::kWasserstein2: p.key = Key::kBiased; p.with_sigma = true; break;
    }
    return p;
  }

  /// Writes q' (zero-padded: padded_dim floats of mean into out, and of sigma into out_sigma when
  /// with_sigma) and sets the per-query terms.
  void fill(const GaussianView& q, size_t padded_dim, float* out, float* out_sigma) {
    std::memset(out, 0, padded_dim * sizeof(float));
    if (with_sigma) std::memset(out_sigma, 0, padded_dim * sizeof(float));
    double mm = 0, ss = 0;
    for (size_t i = 0; i < q.dim(); ++i) {
      out[i] = q.mean[i];
      mm += double(q.mean[i]) * q.mean[i];
    }
    if (!q.sigma.empty())
      for (size_t i = 0; i < q.dim(); ++i) {
        ss += double(q.sigma[i]) * q.sigma[i];
        if (with_sigma) out_sigma[i] = q.sigma[i];
      }
    key_mul = 1.0f;
    key_add = 0.0f;
    if (key == Key::kInvNorm) key_mul = mm > 0 ? static_cast<float>(1.0 / std::sqrt(mm)) : 0.0f;
    if (key == Key::kBiased) key_add = static_cast<float>(-(mm + ss));
  }

  /// The per-row constants key_of reads (nullptr for a plain key): a graph search prefetches
  /// them with the row, as they are read at random too.
  const float* row_constants(const VectorStore& s) const {
    switch (key) {
      case Key::kPlain: return nullptr;
      case Key::kInvNorm: return s.inv_norms();
      case Key::kBiased: return s.biases();
    }
    return nullptr;
  }

  /// Ranking key of a dot product against row r.
  float key_of(float dot, const VectorStore& s, size_t r) const {
    switch (key) {
      case Key::kPlain: return dot;
      case Key::kInvNorm: return dot * s.inv_norms()[r];
      case Key::kBiased: return 2.0f * dot + s.biases()[r];
    }
    return dot;
  }
  float score_of(float k) const { return k * key_mul + key_add; }
};

/// Re-scores candidate rows by the Monte Carlo match probability; returns the best k, best first.
std::vector<Hit> rescore_match_prob(const VectorStore& store, const GaussianView& q,
                                    const std::vector<uint32_t>& rows, size_t k, const MatchProbParams& mc);

}  // namespace clasp::index
