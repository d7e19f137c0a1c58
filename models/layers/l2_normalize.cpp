#include "models/layers/l2_normalize.h"

namespace clasp::models {

template <typename S>
void l2_normalize_forward(const Mat<S>& x, Mat<S>& y, L2NormalizeCache<S>& cache) {
  cache.norm = x.rowwise().norm().cwiseMax(static_cast<S>(1e-12));
  y = cache.norm.cwiseInverse().asDiagonal() * x;
  cache.y = y;
}

template <typename S>
void l2_normalize_backward(const L2NormalizeCache<S>& cache, const Mat<S>& dy, Mat<S>& dx) {
  const Eigen::Matrix<S, Eigen::Dynamic, 1> dots = cache.y.cwiseProduct(dy).rowwise().sum();
  Mat<S> g = dy - dots.asDiagonal() * cache.y;
  dx = cache.norm.cwiseInverse().asDiagonal() * g;
}

template void l2_normalize_forward<float>(const Mat<float>&, Mat<float>&, L2NormalizeCache<float>&);
template void l2_normalize_forward<double>(const Mat<double>&, Mat<double>&,
                                           L2NormalizeCache<double>&);
template void l2_normalize_backward<float>(const L2NormalizeCache<float>&, const Mat<float>&,
                                           Mat<float>&);
template void l2_normalize_backward<double>(const L2NormalizeCache<double>&, const Mat<double>&,
                                            Mat<double>&);

}  // namespace clasp::models
