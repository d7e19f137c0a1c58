// Binary cross-entropy on logits, averaged over all elements (numerically stable form):
//   loss = mean( max(x, 0) - x y + log(1 + exp(-|x|)) ),  x a logit, y a target in [0, 1].
// Used by the policy's done head (p(done | z, s_t)).
#pragma once

#include "models/core/tensor.h"

namespace clasp::models {

/// logits, targets (N, D), targets in [0, 1]. Returns the loss and writes
/// dlogits = (sigmoid(x) - y) / (N*D) (upstream gradient 1). Shape mismatch, empty input,
/// non-finite values or targets outside [0, 1] -> clasp::Error.
template <typename S>
S bce_with_logits_loss(const Mat<S>& logits, const Mat<S>& targets, Mat<S>* dlogits);

/// Elementwise logistic sigmoid 1 / (1 + exp(-x)), stable for large |x|.
template <typename S>
Mat<S> sigmoid(const Mat<S>& x);

}  // namespace clasp::models
