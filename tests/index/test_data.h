// Seeded synthetic items for the index tests: unit-norm means (random or low-rank, like learned
// embeddings) and log-uniform sigmas in [0.02, 0.3].
#pragma once

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "common/rng.h"
#include "index/index.h"

namespace clasp::index::testing {

/// n items of dimension d; low_rank > 0 draws means from a shared rank-`low_rank` subspace plus 30%
/// isotropic noise. Ids are id0, id0+1, ...; modality alternates; label = "L<i % labels>".
inline std::vector<Item> make_items(size_t n, size_t d, uint64_t seed, size_t low_rank = 0,
                                    uint64_t id0 = 0, size_t labels = 10) {
  Rng rng(seed);
  std::vector<double> basis(low_rank * d);
  Rng brng(1234);  // the subspace is shared by every call, so queries and items live in it
  for (auto& v : basis) v = brng.normal();
  std::vector<Item> items(n);
  for (size_t i = 0; i < n; ++i) {
    Item& it = items[i];
    it.id = id0 + i;
    it.modality = i % 2 ? Modality::kText : Modality::kBehaviour;
    it.meta.label = "L" + std::to_string(i % labels);
    it.mean.resize(d);
    it.sigma.resize(d);
    std::vector<double> m(d, 0.0);
    if (low_rank) {
      for (size_t r = 0; r < low_rank; ++r) {
        const double c = rng.normal();
        for (size_t j = 0; j < d; ++j) m[j] += c * basis[r * d + j] / std::sqrt(double(d));
      }
      for (size_t j = 0; j < d; ++j) m[j] += 0.3 * rng.normal() * std::sqrt(double(low_rank) / d);
    } else {
      for (size_t j = 0; j < d; ++j) m[j] = rng.normal();
    }
    double nn = 0;
    for (double v : m) nn += v * v;
    nn = std::sqrt(nn);
    for (size_t j = 0; j < d; ++j) {
      it.mean[j] = static_cast<float>(m[j] / nn);
      it.sigma[j] = static_cast<float>(std::exp(rng.uniform(std::log(0.02), std::log(0.3))));
    }
  }
  return items;
}

inline std::vector<GaussianView> views(const std::vector<Item>& items) {
  std::vector<GaussianView> v;
  for (const Item& it : items) v.push_back(it.view());
  return v;
}

/// Every field of two items is equal (a failure names the field).
inline void expect_item_eq(const Item& a, const Item& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.modality, b.modality);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.sigma, b.sigma);
  EXPECT_EQ(a.meta, b.meta);
}

}  // namespace clasp::index::testing
