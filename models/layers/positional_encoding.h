// Fixed sinusoidal positional encoding added to a (B*T, C) batch: row b*T + t gets
// PE(t, 2i) = sin(t / 10000^(2i/C)), PE(t, 2i+1) = cos(...). No parameters, so any length works
// and the backward pass is the identity (dx = dy).
#pragma once

#include "models/core/tensor.h"

namespace clasp::models {

/// x (B*T, C) += PE for positions 0..T-1 of each of the layout's sequences.
template <typename S>
void positional_encoding_forward(const SeqLayout& layout, Mat<S>& x);
/// The (T, C) table itself (for tests and for decoders that add it one position at a time).
template <typename S>
Mat<S> positional_table(int max_len, int dim);

}  // namespace clasp::models
