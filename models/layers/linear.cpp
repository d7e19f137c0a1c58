#include "models/layers/linear.h"

#include <cmath>

namespace clasp::models {

template <typename S>
LinearT<S>::LinearT(const std::string& name, int in, int out, Rng& rng, bool bias)
    : weight_(name + ".weight", in, out, true), bias_(name + ".bias", 1, out, false),
      has_bias_(bias) {
  CLASP_CHECK(in > 0 && out > 0, "Linear ", name, ": dimensions must be positive, got ", in, "x",
              out);
  weight_.init_normal(rng, 1.0 / std::sqrt(static_cast<double>(in)));
}

template <typename S>
void LinearT<S>::apply(const Mat<S>& x, Mat<S>& y) const {
  CLASP_ASSERT(x.cols() == weight_.value.rows(), "Linear ", weight_.name, ": input width ",
               x.cols(), " != ", weight_.value.rows());
  y.resize(x.rows(), weight_.value.cols());
  y.noalias() = x * weight_.value;
  if (has_bias_) y.rowwise() += bias_.value.row(0);
}

template <typename S>
void LinearT<S>::forward(const Mat<S>& x, Mat<S>& y, Cache& cache) const {
  cache.x = x;
  apply(x, y);
}

template <typename S>
void LinearT<S>::backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx) {
  CLASP_ASSERT(dy.rows() == cache.x.rows() && dy.cols() == weight_.value.cols());
  weight_.grad.noalias() += cache.x.transpose() * dy;
  if (has_bias_) bias_.grad.row(0) += dy.colwise().sum();
  dx.resize(dy.rows(), weight_.value.rows());
  dx.noalias() = dy * weight_.value.transpose();
}

template <typename S>
void LinearT<S>::collect(ParamList<S>& out) {
  out.push_back(&weight_);
  if (has_bias_) out.push_back(&bias_);
}

template class LinearT<float>;
template class LinearT<double>;

}  // namespace clasp::models
