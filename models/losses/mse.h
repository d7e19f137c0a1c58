// Mean squared error over all elements: loss = mean((pred - target)^2). pred, target (N, D).
#pragma once

#include "models/core/tensor.h"

namespace clasp::models {

/// Returns the loss and writes dpred = 2 (pred - target) / (N*D) (upstream gradient 1).
template <typename S>
S mse_loss(const Mat<S>& pred, const Mat<S>& target, Mat<S>* dpred);

}  // namespace clasp::models
