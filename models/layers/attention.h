// Multi-head self-attention over a padded batch. x, y (B*T, C) in the batch layout of
// core/tensor.h; H heads of width C/H. Keys beyond a sequence's length are masked out (padding
// mask); with `causal`, query t also ignores keys > t (decoders). Padded query rows still attend
// to the real keys, so they stay finite; callers ignore them.
//   qkv = x Wqkv + bqkv            (B*T, 3C): [Q | K | V], head h in columns h*dh .. h*dh+dh-1
//   P_bh = softmax(Q K^T / sqrt(dh) + mask)   (T, T) per sequence b and head h
//   O_bh = P_bh V                  (T, dh), written into att (B*T, C)
//   y = att Wo + bo
#pragma once

#include <string>
#include <vector>

#include "models/layers/linear.h"

namespace clasp::models {

template <typename S>
class MultiHeadAttentionT {
 public:
  struct Cache {
    typename LinearT<S>::Cache qkv_cache, out_cache;
    Mat<S> qkv;              // (B*T, 3C)
    std::vector<Mat<S>> p;   // B*H matrices (T, T): attention weights
    SeqLayout layout;
    bool causal = false;
  };

  /// Keys and values of the positions one sequence has consumed so far (rows [0, len) of k and
  /// v, each (capacity, C), head h in columns h*dh ..), for decoding a few positions at a time.
  struct KvCache {
    Mat<S> k, v;
    int len = 0;
  };

  MultiHeadAttentionT() = default;
  MultiHeadAttentionT(const std::string& name, int dim, int heads, Rng& rng);

  void forward(const Mat<S>& x, const SeqLayout& layout, bool causal, Mat<S>& y,
               Cache& cache) const;
  /// Inference, causal: x (m, C) holds the next m positions of ONE sequence; they attend to the
  /// kv.len cached positions and causally to each other, and their keys and values are appended
  /// to kv (grown as needed). y (m, C) equals rows [len, len + m) of a causal forward() over the
  /// whole sequence, at O(m * (len + m)) attention cost instead of recomputing every position.
  void forward_append(const Mat<S>& x, KvCache& kv, Mat<S>& y) const;
  /// Inference, causal, many sequences one position each: row b of x (B, C) is the next position
  /// of the sequence cached in *kvs[b]; it attends to that cache and itself, and is appended to
  /// it. Row b of y equals forward_append of that row alone; the projections run as one (B, C)
  /// product instead of B matrix-vector ones (beam search's step over its hypotheses).
  void forward_append_rows(const Mat<S>& x, const std::vector<KvCache*>& kvs, Mat<S>& y) const;
  /// dy (B*T, C) -> dx (B*T, C); accumulates into Wqkv, bqkv, Wo, bo.
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);

  void collect(ParamList<S>& out) {
    qkv_.collect(out);
    out_.collect(out);
  }
  int dim() const { return dim_; }
  int heads() const { return heads_; }

 private:
  LinearT<S> qkv_, out_;
  int dim_ = 0, heads_ = 0;
};

extern template class MultiHeadAttentionT<float>;
extern template class MultiHeadAttentionT<double>;

}  // namespace clasp::models
