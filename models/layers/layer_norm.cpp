#include "models/layers/layer_norm.h"

#include <cmath>

namespace clasp::models {

template <typename S>
LayerNormT<S>::LayerNormT(const std::string& name, int dim, double eps)
    : gamma_(name + ".gamma", 1, dim, false), beta_(name + ".beta", 1, dim, false), eps_(eps) {
  gamma_.value.setOnes();
}

template <typename S>
void LayerNormT<S>::forward(const Mat<S>& x, Mat<S>& y, Cache& cache) const {
  const Eigen::Index n = x.rows(), c = x.cols();
  CLASP_ASSERT(c == gamma_.value.cols(), "LayerNorm ", gamma_.name, ": width ", c);
  cache.xhat.resize(n, c);
  cache.rstd.resize(n);
  y.resize(n, c);
  for (Eigen::Index i = 0; i < n; ++i) {
    const S mean = x.row(i).mean();
    const S var = (x.row(i).array() - mean).square().mean();
    const S rstd = S(1) / std::sqrt(var + static_cast<S>(eps_));
    cache.rstd(i) = rstd;
    cache.xhat.row(i) = (x.row(i).array() - mean) * rstd;
    y.row(i) = cache.xhat.row(i).cwiseProduct(gamma_.value.row(0)) + beta_.value.row(0);
  }
}

template <typename S>
void LayerNormT<S>::backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx) {
  // With g = dy * gamma: dx = rstd * (g - mean(g) - xhat * mean(g * xhat)).
  const Eigen::Index n = dy.rows(), c = dy.cols();
  dx.resize(n, c);
  gamma_.grad.row(0) += (dy.cwiseProduct(cache.xhat)).colwise().sum();
  beta_.grad.row(0) += dy.colwise().sum();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto g = (dy.row(i).cwiseProduct(gamma_.value.row(0))).eval();
    const S mg = g.mean();
    const S mgx = g.cwiseProduct(cache.xhat.row(i)).mean();
    dx.row(i) = cache.rstd(i) * (g.array() - mg - cache.xhat.row(i).array() * mgx);
  }
}

template class LayerNormT<float>;
template class LayerNormT<double>;

}  // namespace clasp::models
