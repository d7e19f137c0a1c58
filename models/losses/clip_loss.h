// CLIP's symmetric contrastive loss. za (N + M, D), zb (N, D): row i < N of za and row i of zb are
// a positive pair, every other row of the other side is a negative. The M extra rows of za (M = 0
// is CLIP) pair with nothing: they are extra negatives of every zb row only (CE over columns),
// e.g. near-miss texts of a behaviour batch (models/train/text_negatives.h).
//   logits = exp(log_scale) * za zb^T            (N + M, N); exp(log_scale) = 1 / temperature
//   loss = 0.5 * (CE over the first N rows + CE over columns), each averaged over the N pairs
// The temperature is learnable when the caller trains log_scale (gradient returned) or fixed
// when it ignores that gradient.
#pragma once

#include "models/core/tensor.h"

namespace clasp::models {

template <typename S>
struct ClipLossCache {
  Mat<S> za, zb;      // (N + M, D), (N, D) inputs
  Mat<S> logits;      // (N + M, N)
  Mat<S> p_rows;      // (N, N) row-wise softmax of the first N rows (a -> b)
  Mat<S> p_cols;      // (N + M, N) column-wise softmax (b -> a)
  S scale = 1;
};

/// Returns the loss; za (N + M, D), zb (N, D) with N >= 1, M >= 0.
template <typename S>
S clip_loss_forward(const Mat<S>& za, const Mat<S>& zb, S log_scale, ClipLossCache<S>& cache);
/// Writes (not accumulates) dza (N + M, D), dzb (N, D) and dlog_scale for an upstream gradient of 1.
template <typename S>
void clip_loss_backward(const ClipLossCache<S>& cache, Mat<S>& dza, Mat<S>& dzb, S& dlog_scale);

}  // namespace clasp::models
