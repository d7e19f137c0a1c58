// Token cross-entropy: logits (N, V), targets (N) in [0, V) or ignore_index. The loss is the mean
// of -log softmax(logits_i)[target_i] over the rows whose target is not ignored (0 if none).
#pragma once

#include <span>
#include <vector>

#include "models/core/tensor.h"

namespace clasp::models {

template <typename S>
struct CrossEntropyCache {
  Mat<S> probs;              // (N, V) softmax
  std::vector<int> targets;  // (N)
  int ignore_index = -1;
  int count = 0;             // rows that count
};

template <typename S>
S cross_entropy_forward(const Mat<S>& logits, std::span<const int> targets, int ignore_index,
                        CrossEntropyCache<S>& cache);
/// Writes dlogits (N, V) for an upstream gradient of 1; ignored rows get zeros.
template <typename S>
void cross_entropy_backward(const CrossEntropyCache<S>& cache, Mat<S>& dlogits);

}  // namespace clasp::models
