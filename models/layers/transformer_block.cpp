#include "models/layers/transformer_block.h"

namespace clasp::models {

template <typename S>
TransformerBlockT<S>::TransformerBlockT(const std::string& name, int dim, int heads, int ffn_dim,
                                        double dropout, Rng& rng)
    : ln1_(name + ".ln1", dim), ln2_(name + ".ln2", dim), attn_(name + ".attn", dim, heads, rng),
      fc1_(name + ".fc1", dim, ffn_dim, rng), fc2_(name + ".fc2", ffn_dim, dim, rng),
      dropout_(dropout) {}

template <typename S>
void TransformerBlockT<S>::forward(const Mat<S>& x, const SeqLayout& layout, bool causal,
                                   Mat<S>& y, Cache& c, Rng* rng) const {
  Mat<S> t, u;
  ln1_.forward(x, t, c.ln1);
  attn_.forward(t, layout, causal, u, c.attn);
  dropout_forward(dropout_, u, t, c.drop_attn, rng);
  Mat<S> h = x + t;
  ln2_.forward(h, t, c.ln2);
  fc1_.forward(t, c.fc1_out, c.fc1);
  activation_forward(Activation::kGelu, c.fc1_out, u);
  fc2_.forward(u, t, c.fc2);
  dropout_forward(dropout_, t, u, c.drop_mlp, rng);
  y = h + u;
}

template <typename S>
template <typename Attend>
void TransformerBlockT<S>::append_step(const Mat<S>& x, Attend&& attend, Mat<S>& y) const {
  typename LayerNormT<S>::Cache ln;  // scratch: nothing is kept for a backward pass
  Mat<S> t, u;
  ln1_.forward(x, t, ln);
  attend(t, u);
  Mat<S> h = x + u;
  ln2_.forward(h, t, ln);
  fc1_.apply(t, u);
  activation_forward(Activation::kGelu, u, t);
  fc2_.apply(t, u);
  y = h + u;
}

template <typename S>
void TransformerBlockT<S>::forward_append(const Mat<S>& x, typename MultiHeadAttentionT<S>::KvCache& kv,
                                          Mat<S>& y) const {
  append_step(x, [&](const Mat<S>& t, Mat<S>& u) { attn_.forward_append(t, kv, u); }, y);
}

template <typename S>
void TransformerBlockT<S>::forward_append_rows(
    const Mat<S>& x, const std::vector<typename MultiHeadAttentionT<S>::KvCache*>& kvs, Mat<S>& y) const {
  append_step(x, [&](const Mat<S>& t, Mat<S>& u) { attn_.forward_append_rows(t, kvs, u); }, y);
}

template <typename S>
void TransformerBlockT<S>::backward(const Cache& c, const Mat<S>& dy, Mat<S>& dx) {
  Mat<S> t, u;
  dropout_backward(c.drop_mlp, dy, t);
  fc2_.backward(c.fc2, t, u);
  activation_backward(Activation::kGelu, c.fc1_out, u, t);
  fc1_.backward(c.fc1, t, u);
  ln2_.backward(c.ln2, u, t);
  Mat<S> dh = dy + t;  // residual
  dropout_backward(c.drop_attn, dh, t);
  attn_.backward(c.attn, t, u);
  ln1_.backward(c.ln1, u, t);
  dx = dh + t;
}

template <typename S>
void TransformerBlockT<S>::collect(ParamList<S>& out) {
  ln1_.collect(out);
  attn_.collect(out);
  ln2_.collect(out);
  fc1_.collect(out);
  fc2_.collect(out);
}

template class TransformerBlockT<float>;
template class TransformerBlockT<double>;

}  // namespace clasp::models
