#include "models/layers/embedding.h"

namespace clasp::models {

template <typename S>
EmbeddingT<S>::EmbeddingT(const std::string& name, int vocab, int dim, Rng& rng, double stddev)
    : table_(name + ".table", vocab, dim, false) {
  CLASP_CHECK(vocab > 0 && dim > 0, "Embedding ", name, ": bad shape ", vocab, "x", dim);
  table_.init_normal(rng, stddev);
}

template <typename S>
void EmbeddingT<S>::forward(std::span<const int> ids, Mat<S>& y, Cache& cache) const {
  const int n = static_cast<int>(ids.size());
  y.resize(n, table_.value.cols());
  for (int i = 0; i < n; ++i) {
    CLASP_CHECK(ids[i] >= 0 && ids[i] < table_.value.rows(), "Embedding ", table_.name,
                ": token id ", ids[i], " outside [0, ", table_.value.rows(), ")");
    y.row(i) = table_.value.row(ids[i]);
  }
  cache.ids.assign(ids.begin(), ids.end());
}

template <typename S>
void EmbeddingT<S>::backward(const Cache& cache, const Mat<S>& dy) {
  CLASP_ASSERT(dy.rows() == static_cast<Eigen::Index>(cache.ids.size()));
  for (size_t i = 0; i < cache.ids.size(); ++i)
    table_.grad.row(cache.ids[i]) += dy.row(static_cast<Eigen::Index>(i));
}

template class EmbeddingT<float>;
template class EmbeddingT<double>;

}  // namespace clasp::models
