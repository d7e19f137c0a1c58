// L pre-LN transformer blocks followed by a final LayerNorm: x (B*T, C) -> y (B*T, C).
#pragma once

#include <string>
#include <vector>

#include "models/layers/layer_norm.h"
#include "models/layers/transformer_block.h"

namespace clasp::models {

struct TransformerConfig {
  int d_model = 64;
  int layers = 2;
  int heads = 2;
  int ffn = 128;
  double dropout = 0.1;
};

template <typename S>
class TransformerStackT {
 public:
  struct Cache {
    std::vector<typename TransformerBlockT<S>::Cache> blocks;
    typename LayerNormT<S>::Cache ln;
  };

  TransformerStackT() = default;
  TransformerStackT(const std::string& name, const TransformerConfig& c, Rng& rng);

  /// rng == nullptr: inference (no dropout).
  void forward(const Mat<S>& x, const SeqLayout& layout, bool causal, Mat<S>& y, Cache& cache,
               Rng* rng) const;
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);
  void collect(ParamList<S>& out);

 private:
  std::vector<TransformerBlockT<S>> blocks_;
  LayerNormT<S> ln_;
};

extern template class TransformerStackT<float>;
extern template class TransformerStackT<double>;

}  // namespace clasp::models
