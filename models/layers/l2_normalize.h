// Row-wise L2 normalisation: y_i = x_i / ||x_i||. x, y (N, C). Used to put embedding means on the
// unit sphere, so sigma lives on the same scale for every item and the CLIP temperature is
// meaningful.
#pragma once

#include "models/core/tensor.h"

namespace clasp::models {

template <typename S>
struct L2NormalizeCache {
  Mat<S> y;                                  // (N, C) the output
  Eigen::Matrix<S, Eigen::Dynamic, 1> norm;  // (N) ||x_i|| (clamped below by 1e-12)
};

template <typename S>
void l2_normalize_forward(const Mat<S>& x, Mat<S>& y, L2NormalizeCache<S>& cache);
/// dx_i = (dy_i - y_i (y_i . dy_i)) / ||x_i||.
template <typename S>
void l2_normalize_backward(const L2NormalizeCache<S>& cache, const Mat<S>& dy, Mat<S>& dx);

}  // namespace clasp::models
