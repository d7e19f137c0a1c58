// Synthetic benchmark data matching the project notes on vector search (docs/index.md quotes them): unit-norm means, either uniform
// on the sphere ("random") or a shared rank-32 subspace plus 30% isotropic noise ("lowrank", like
// learned embeddings); sigmas log-uniform in [0.02, 0.3]. Generated in chunks with fixed seeds.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "common/rng.h"
#include "index/index.h"

namespace clasp::index::bench {

class DataGen {
 public:
  DataGen(size_t d, bool low_rank, uint64_t seed) : d_(d), low_rank_(low_rank), rng_(seed) {
    Rng b(1234);
    basis_.resize(kRank * d);
    for (auto& v : basis_) v = static_cast<float>(b.normal() / std::sqrt(double(d)));
  }
  /// Items [id0, id0 + n).
  std::vector<Item> items(size_t n, uint64_t id0) {
    std::vector<Item> out(n);
    std::vector<double> m(d_);
    for (size_t i = 0; i < n; ++i) {
      Item& it = out[i];
      it.id = id0 + i;
      it.modality = Modality::kBehaviour;
      it.meta.label = "L" + std::to_string((id0 + i) % 100);
      std::fill(m.begin(), m.end(), 0.0);
      if (low_rank_) {
        for (size_t r = 0; r < kRank; ++r) {
          const double c = rng_.normal();
          for (size_t j = 0; j < d_; ++j) m[j] += c * basis_[r * d_ + j];
        }
        const double noise = 0.3 * std::sqrt(double(kRank) / d_);
        for (size_t j = 0; j < d_; ++j) m[j] += noise * rng_.normal();
      } else {
        for (size_t j = 0; j < d_; ++j) m[j] = rng_.normal();
      }
      double nn = 0;
      for (double v : m) nn += v * v;
      nn = 1.0 / std::sqrt(nn);
      it.mean.resize(d_);
      it.sigma.resize(d_);
      for (size_t j = 0; j < d_; ++j) {
        it.mean[j] = static_cast<float>(m[j] * nn);
        it.sigma[j] = static_cast<float>(std::exp(rng_.uniform(std::log(0.02), std::log(0.3))));
      }
    }
    return out;
  }

 private:
  static constexpr size_t kRank = 32;
  size_t d_;
  bool low_rank_;
  Rng rng_;
  std::vector<float> basis_;
};

}  // namespace clasp::index::bench
