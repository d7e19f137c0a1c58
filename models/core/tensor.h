// Tensors and the batch layout, stated once for the whole models module.
//
// Every activation is an Eigen RowMajor matrix with ONE ROW PER TOKEN (or per sample) and one
// column per channel: a batch of B sequences padded to length T is a (B*T) x C matrix whose row
// b*T + t is token t of sequence b. Row-major makes a sequence a contiguous block of rows, so a
// per-sequence view is a plain Eigen block and per-row ops (layer norm, softmax) walk memory in
// order. Which rows are real is carried by SeqLayout (per-sequence lengths, padding at the end).
//
// Layers are templated on the scalar: float for training and inference, double for the
// finite-difference gradient checks (tests/support/gradcheck), which makes the checks tight
// (relative error ~1e-7) instead of fighting float round-off with loose tolerances.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "common/error.h"

namespace clasp::models {

/// A row-major dynamic matrix: rows are tokens/samples, columns are channels.
template <typename S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A row vector (biases, layer-norm gains): broadcast over rows.
template <typename S>
using RowVec = Eigen::Matrix<S, 1, Eigen::Dynamic>;

using MatF = Mat<float>;
using MatD = Mat<double>;

/// Which rows of a (batch*max_len) x C activation are real tokens. Padding is at the end of each
/// sequence; every sequence has at least one real token.
struct SeqLayout {
  int batch = 0;
  int max_len = 0;
  std::vector<int> lengths;  // batch entries, each in [1, max_len]

  int rows() const { return batch * max_len; }
  bool valid(int b, int t) const { return t < lengths[static_cast<size_t>(b)]; }

  /// A layout of `lengths`, padded to the longest.
  static SeqLayout from_lengths(std::vector<int> lengths) {
    SeqLayout l;
    l.batch = static_cast<int>(lengths.size());
    for (int n : lengths) {
      CLASP_CHECK(n >= 1, "SeqLayout: every sequence needs at least one token, got length ", n);
      l.max_len = std::max(l.max_len, n);
    }
    l.lengths = std::move(lengths);
    return l;
  }
};

}  // namespace clasp::models
