// Fully connected layer: y = x W + b. x (N, in), W (in, out), b (1, out), y (N, out).
#pragma once

#include <string>

#include "models/core/parameter.h"

namespace clasp::models {

template <typename S>
class LinearT {
 public:
  struct Cache {
    Mat<S> x;  // (N, in): the input, for dW = x^T dy
  };

  LinearT() = default;
  /// Weights ~ N(0, 1/in) (LeCun), bias zero; `bias` = false drops the bias term.
  LinearT(const std::string& name, int in, int out, Rng& rng, bool bias = true);

  /// x (N, in) -> y (N, out); stores x in the cache.
  void forward(const Mat<S>& x, Mat<S>& y, Cache& cache) const;
  /// dy (N, out) -> dx (N, in); accumulates dW += x^T dy, db += colsum(dy).
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);
  /// Forward without keeping a cache (inference).
  void apply(const Mat<S>& x, Mat<S>& y) const;

  void collect(ParamList<S>& out);
  int in_dim() const { return static_cast<int>(weight_.value.rows()); }
  int out_dim() const { return static_cast<int>(weight_.value.cols()); }
  Parameter<S>& weight() { return weight_; }
  Parameter<S>& bias() { return bias_; }

 private:
  Parameter<S> weight_, bias_;
  bool has_bias_ = true;
};

extern template class LinearT<float>;
extern template class LinearT<double>;

}  // namespace clasp::models
