#include "index/scoring.h"

#include <algorithm>

namespace clasp::index {

std::vector<Hit> rescore_match_prob(const VectorStore& store, const GaussianView& q,
                                    const std::vector<uint32_t>& rows, size_t k, const MatchProbParams& mc) {
  const size_t d = store.dim();
  const std::vector<float> zq = draw_samples(q, kQueryStream, mc);
  std::vector<Hit> hits(rows.size());
#pragma omp parallel for schedule(dynamic, 8) if (rows.size() > 64)
  for (size_t c = 0; c < rows.size(); ++c) {
    std::vector<float> mean(store.padded_dim()), sigma(store.padded_dim());  // decoded (any storage)
    store.decode_means(rows[c], 1, mean.data());
    store.decode_sigmas(rows[c], 1, sigma.data());
    const GaussianView x{{mean.data(), d}, {sigma.data(), d}};
    const std::vector<float> zx = draw_samples(x, store.id(rows[c]), mc);
    hits[c] = {store.id(rows[c]), static_cast<float>(match_prob_from_samples(zq.data(), zx.data(), d, mc))};
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return a.score != b.score ? a.score > b.score : a.id < b.id;
  });
  if (hits.size() > k) hits.resize(k);
  return hits;
}

}  // namespace clasp::index
