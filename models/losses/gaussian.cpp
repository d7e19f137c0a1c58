#include "models/losses/gaussian.h"

#include "models/layers/activations.h"

namespace clasp::models {

template <typename S>
void sigma_forward(SigmaKind kind, const Mat<S>& raw, Mat<S>& sigma) {
  if (kind == SigmaKind::kExp) {
    sigma = raw.array().exp().matrix();
  } else {
    softplus_forward(raw, sigma);
    sigma.array() += static_cast<S>(kSigmaFloor);
  }
}

template <typename S>
void sigma_backward(SigmaKind kind, const Mat<S>& raw, const Mat<S>& sigma, const Mat<S>& dsigma,
                    Mat<S>& draw) {
  if (kind == SigmaKind::kExp)
    draw = dsigma.cwiseProduct(sigma);
  else
    softplus_backward(raw, dsigma, draw);
}

template <typename S>
Mat<S> standard_normal(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  Mat<S> eps(rows, cols);
  for (Eigen::Index i = 0; i < eps.size(); ++i) eps.data()[i] = static_cast<S>(rng.normal());
  return eps;
}

template <typename S>
void reparam_forward(const Mat<S>& mu, const Mat<S>& sigma, const Mat<S>& eps, Mat<S>& z) {
  CLASP_ASSERT(mu.rows() == sigma.rows() && mu.cols() == sigma.cols() && eps.rows() == mu.rows() &&
               eps.cols() == mu.cols());
  z = mu + eps.cwiseProduct(sigma);
}

template <typename S>
void reparam_backward(const Mat<S>& eps, const Mat<S>& dz, Mat<S>& dmu, Mat<S>& dsigma) {
  dmu += dz;
  dsigma += dz.cwiseProduct(eps);
}

template <typename S>
S kl_standard_normal(const Mat<S>& mu, const Mat<S>& sigma, S weight, Mat<S>* dmu,
                     Mat<S>* dsigma) {
  // KL = 0.5 * sum(mu^2 + sigma^2 - 1 - 2 log sigma), per row; mean over rows.
  const S n = static_cast<S>(mu.rows());
  const S kl = S(0.5) *
               (mu.array().square() + sigma.array().square() - S(1) - S(2) * sigma.array().log())
                   .sum() /
               n;
  if (weight != S(0)) {
    if (dmu) *dmu += mu * (weight / n);
    if (dsigma) *dsigma += ((sigma.array() - sigma.array().inverse()) * (weight / n)).matrix();
  }
  return kl;
}

#define CLASP_INSTANTIATE(S)                                                                    \
  template void sigma_forward<S>(SigmaKind, const Mat<S>&, Mat<S>&);                            \
  template void sigma_backward<S>(SigmaKind, const Mat<S>&, const Mat<S>&, const Mat<S>&,       \
                                  Mat<S>&);                                                     \
  template Mat<S> standard_normal<S>(Eigen::Index, Eigen::Index, Rng&);                         \
  template void reparam_forward<S>(const Mat<S>&, const Mat<S>&, const Mat<S>&, Mat<S>&);       \
  template void reparam_backward<S>(const Mat<S>&, const Mat<S>&, Mat<S>&, Mat<S>&);            \
  template S kl_standard_normal<S>(const Mat<S>&, const Mat<S>&, S, Mat<S>*, Mat<S>*);
CLASP_INSTANTIATE(float)
CLASP_INSTANTIATE(double)
#undef CLASP_INSTANTIATE

}  // namespace clasp::models
