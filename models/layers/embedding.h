// Token embedding lookup: ids (N) -> y (N, dim), row i = table[ids[i]].
#pragma once

#include <span>
#include <string>
#include <vector>

#include "models/core/parameter.h"

namespace clasp::models {

template <typename S>
class EmbeddingT {
 public:
  struct Cache {
    std::vector<int> ids;
  };

  EmbeddingT() = default;
  /// Table (vocab, dim) ~ N(0, stddev^2).
  EmbeddingT(const std::string& name, int vocab, int dim, Rng& rng, double stddev = 0.1);

  /// ids (N), each in [0, vocab) (checked: an out-of-range id is a caller error) -> y (N, dim).
  void forward(std::span<const int> ids, Mat<S>& y, Cache& cache) const;
  /// Accumulates dy rows into the table rows of the cached ids (inputs are discrete: no dx).
  void backward(const Cache& cache, const Mat<S>& dy);

  void collect(ParamList<S>& out) { out.push_back(&table_); }
  int vocab() const { return static_cast<int>(table_.value.rows()); }
  int dim() const { return static_cast<int>(table_.value.cols()); }
  Parameter<S>& table() { return table_; }
  const Parameter<S>& table() const { return table_; }

 private:
  Parameter<S> table_;
};

extern template class EmbeddingT<float>;
extern template class EmbeddingT<double>;

}  // namespace clasp::models
