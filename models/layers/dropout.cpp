#include "models/layers/dropout.h"

namespace clasp::models {

template <typename S>
void dropout_forward(double p, const Mat<S>& x, Mat<S>& y, DropoutCache<S>& cache, Rng* rng) {
  CLASP_CHECK(p >= 0.0 && p < 1.0, "dropout probability must be in [0, 1), got ", p);
  if (rng == nullptr || p == 0.0) {
    cache.mask.resize(0, 0);
    y = x;
    return;
  }
  const S keep = static_cast<S>(1.0 / (1.0 - p));
  cache.mask.resize(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    cache.mask.data()[i] = rng->uniform() < p ? S(0) : keep;
  y = x.cwiseProduct(cache.mask);
}

template <typename S>
void dropout_backward(const DropoutCache<S>& cache, const Mat<S>& dy, Mat<S>& dx) {
  if (cache.mask.size() == 0) {
    dx = dy;
    return;
  }
  dx = dy.cwiseProduct(cache.mask);
}

template void dropout_forward<float>(double, const Mat<float>&, Mat<float>&, DropoutCache<float>&,
                                     Rng*);
template void dropout_forward<double>(double, const Mat<double>&, Mat<double>&,
                                      DropoutCache<double>&, Rng*);
template void dropout_backward<float>(const DropoutCache<float>&, const Mat<float>&, Mat<float>&);
template void dropout_backward<double>(const DropoutCache<double>&, const Mat<double>&,
                                       Mat<double>&);

}  // namespace clasp::models
