#include "models/nets/gaussian_head.h"

namespace clasp::models {

template <typename S>
GaussianHeadT<S>::GaussianHeadT(const std::string& name, const GaussianHeadConfig& c, Rng& rng)
    : config_(c),
      mlp_(name, {c.in_dim, c.hidden, c.hidden, 2 * c.embed_dim}, Activation::kGelu, rng) {
  auto& bias = mlp_.last().bias().value;
  bias.rightCols(c.embed_dim).setConstant(static_cast<S>(c.sigma_init_raw));
}

template <typename S>
void GaussianHeadT<S>::forward(const Mat<S>& x, GaussianOut<S>& out, Cache& c) const {
  const int d = config_.embed_dim;
  Mat<S> h;
  mlp_.forward(x, h, c.mlp);
  c.raw_sigma = h.rightCols(d);
  if (config_.normalize_mean)
    l2_normalize_forward(Mat<S>(h.leftCols(d)), out.mu, c.norm);
  else
    out.mu = h.leftCols(d);
  sigma_forward(config_.sigma, c.raw_sigma, out.sigma);
}

template <typename S>
void GaussianHeadT<S>::backward(const Cache& c, const Mat<S>& dmu, const Mat<S>& dsigma,
                                Mat<S>& dx) {
  const int d = config_.embed_dim;
  Mat<S> dh(dmu.rows(), 2 * d), t, sigma;
  if (config_.normalize_mean) {
    l2_normalize_backward(c.norm, dmu, t);
    dh.leftCols(d) = t;
  } else {
    dh.leftCols(d) = dmu;
  }
  sigma_forward(config_.sigma, c.raw_sigma, sigma);
  sigma_backward(config_.sigma, c.raw_sigma, sigma, dsigma, t);
  dh.rightCols(d) = t;
  if (config_.sigma_detach) {
    Mat<S> below = dh;
    below.rightCols(d).setZero();
    mlp_.backward(c.mlp, dh, below, dx);
  } else {
    mlp_.backward(c.mlp, dh, dx);
  }
}

template class GaussianHeadT<float>;
template class GaussianHeadT<double>;

}  // namespace clasp::models
