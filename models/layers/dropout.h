// Inverted dropout: in training each element is kept with probability 1 - p and scaled by
// 1 / (1 - p); at inference (rng == nullptr or p == 0) it is the identity. x, y (N, C).
#pragma once

#include "common/rng.h"
#include "models/core/tensor.h"

namespace clasp::models {

template <typename S>
struct DropoutCache {
  Mat<S> mask;  // (N, C) of 0 or 1/(1-p); empty when dropout was the identity
};

/// y = x * mask with a mask drawn from `rng`; rng == nullptr means inference (y = x).
template <typename S>
void dropout_forward(double p, const Mat<S>& x, Mat<S>& y, DropoutCache<S>& cache, Rng* rng);
/// dx = dy * mask (dx may alias dy).
template <typename S>
void dropout_backward(const DropoutCache<S>& cache, const Mat<S>& dy, Mat<S>& dx);

}  // namespace clasp::models
