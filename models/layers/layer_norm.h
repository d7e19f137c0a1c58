// Layer normalisation over the channels of each row: y = (x - mean) * rstd * gamma + beta.
// x, y (N, C); gamma, beta (1, C).
#pragma once

#include <string>

#include "models/core/parameter.h"

namespace clasp::models {

template <typename S>
class LayerNormT {
 public:
  struct Cache {
    Mat<S> xhat;               // (N, C) normalised input
    Eigen::Matrix<S, Eigen::Dynamic, 1> rstd;  // (N) 1 / sqrt(var + eps)
  };

  LayerNormT() = default;
  /// gamma = 1, beta = 0.
  LayerNormT(const std::string& name, int dim, double eps = 1e-5);

  void forward(const Mat<S>& x, Mat<S>& y, Cache& cache) const;
  /// dy (N, C) -> dx (N, C); accumulates dgamma, dbeta.
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);

  void collect(ParamList<S>& out) {
    out.push_back(&gamma_);
    out.push_back(&beta_);
  }
  Parameter<S>& gamma() { return gamma_; }
  Parameter<S>& beta() { return beta_; }

 private:
  Parameter<S> gamma_, beta_;
  double eps_ = 1e-5;
};

extern template class LayerNormT<float>;
extern template class LayerNormT<double>;

}  // namespace clasp::models
