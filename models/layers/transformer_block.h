// Pre-LN transformer encoder block (as GPT-2 / ViT): x (B*T, C) ->
//   h = x + Dropout(Attn(LN1(x)))
//   y = h + Dropout(W2 GELU(W1 LN2(h)))      W1 (C, F), W2 (F, C)
// Pre-LN keeps the residual stream un-normalised, which trains stably without warm-up tricks;
// the owner applies a final LayerNorm after the last block.
#pragma once

#include <string>

#include "models/layers/activations.h"
#include "models/layers/attention.h"
#include "models/layers/dropout.h"
#include "models/layers/layer_norm.h"
#include "models/layers/linear.h"

namespace clasp::models {

template <typename S>
class TransformerBlockT {
 public:
  struct Cache {
    typename LayerNormT<S>::Cache ln1, ln2;
    typename MultiHeadAttentionT<S>::Cache attn;
    typename LinearT<S>::Cache fc1, fc2;
    DropoutCache<S> drop_attn, drop_mlp;
    Mat<S> fc1_out;  // (B*T, F) pre-activation
  };

  TransformerBlockT() = default;
  TransformerBlockT(const std::string& name, int dim, int heads, int ffn_dim, double dropout,
                    Rng& rng);

  /// rng == nullptr: inference (no dropout).
  void forward(const Mat<S>& x, const SeqLayout& layout, bool causal, Mat<S>& y, Cache& cache,
               Rng* rng) const;
  /// Inference, causal, one sequence: x (m, C) are its next m positions, kv this block's cache of
  /// the earlier ones (MultiHeadAttentionT::forward_append); y (m, C) equals the matching rows of
  /// forward(causal = true, rng = nullptr) over the whole sequence.
  void forward_append(const Mat<S>& x, typename MultiHeadAttentionT<S>::KvCache& kv, Mat<S>& y) const;
  /// Inference, causal, one position of each of B sequences: row b of x (B, C) continues the
  /// sequence whose cache for this block is *kvs[b] (MultiHeadAttentionT::forward_append_rows).
  void forward_append_rows(const Mat<S>& x, const std::vector<typename MultiHeadAttentionT<S>::KvCache*>& kvs,
                           Mat<S>& y) const;
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);
  void collect(ParamList<S>& out);

 private:
  // The pre-norm residual step around any attention `attend(t, u)` (u = attention of t).
  template <typename Attend>
  void append_step(const Mat<S>& x, Attend&& attend, Mat<S>& y) const;

  LayerNormT<S> ln1_, ln2_;
  MultiHeadAttentionT<S> attn_;
  LinearT<S> fc1_, fc2_;
  double dropout_ = 0.0;
};

extern template class TransformerBlockT<float>;
extern template class TransformerBlockT<double>;

}  // namespace clasp::models
