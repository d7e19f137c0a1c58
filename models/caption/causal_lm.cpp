#include "models/caption/causal_lm.h"

#include <algorithm>

#include "models/losses/cross_entropy.h"

namespace clasp::caption {

template <typename S>
CausalLmT<S>::CausalLmT(const std::string& name, const CausalLmConfig& c, Rng& rng)
    : config_(c),
      tokens_(name + ".tokens", std::max(c.vocab, 1), std::max(c.dim, 1), rng, 0.1),
      positions_(name + ".positions", std::max(c.max_len, 1), std::max(c.dim, 1), rng, 0.1),
      ln_f_(name + ".ln_f", std::max(c.dim, 1)) {
  CLASP_CHECK(c.vocab > kEosToken, "causal LM: vocabulary of ", c.vocab,
              " cannot hold the special tokens");
  CLASP_CHECK(c.dim > 0 && c.layers >= 1 && c.heads >= 1 && c.ffn_dim > 0 && c.max_len > 1,
              "causal LM: bad config (dim ", c.dim, ", layers ", c.layers, ", heads ", c.heads,
              ", ffn ", c.ffn_dim, ", max_len ", c.max_len, ")");
  CLASP_CHECK(c.dropout >= 0 && c.dropout < 1, "causal LM: dropout must be in [0, 1)");
  for (int l = 0; l < c.layers; ++l)
    blocks_.emplace_back(name + ".block" + std::to_string(l), c.dim, c.heads, c.ffn_dim,
                         c.dropout, rng);
  head_ = models::LinearT<S>(name + ".head", c.dim, c.vocab, rng);
}

template <typename S>
void CausalLmT<S>::embed(std::span<const int> ids, Mat<S>& x) const {
  typename models::EmbeddingT<S>::Cache unused;
  tokens_.forward(ids, x, unused);
}

template <typename S>
void CausalLmT<S>::embed_backward(std::span<const int> ids, const Mat<S>& dx) {
  typename models::EmbeddingT<S>::Cache c;
  c.ids.assign(ids.begin(), ids.end());
  tokens_.backward(c, dx);
}

template <typename S>
void CausalLmT<S>::forward(const Mat<S>& x, const models::SeqLayout& layout, Mat<S>& logits,
                           Cache& c, Rng* rng) const {
  CLASP_CHECK(x.rows() == layout.rows() && x.cols() == config_.dim, "causal LM: input ",
              x.rows(), "x", x.cols(), " for a layout of ", layout.rows(), " rows and dim ",
              config_.dim);
  CLASP_CHECK(layout.max_len <= config_.max_len, "causal LM: sequence of ", layout.max_len,
              " tokens exceeds max_len ", config_.max_len);
  CLASP_CHECK(x.allFinite(), "causal LM: non-finite input embedding");
  c.layout = layout;
  std::vector<int> pos(static_cast<size_t>(layout.rows()));
  for (int i = 0; i < layout.rows(); ++i) pos[static_cast<size_t>(i)] = i % layout.max_len;
  Mat<S> h, y;
  positions_.forward(pos, h, c.pos);
  h += x;
  c.blocks.resize(blocks_.size());
  for (size_t l = 0; l < blocks_.size(); ++l) {
    blocks_[l].forward(h, layout, /*causal=*/true, y, c.blocks[l], rng);
    h.swap(y);
  }
  ln_f_.forward(h, y, c.ln_f);
  head_.forward(y, logits, c.head);
}

template <typename S>
void CausalLmT<S>::prepare(DecodeState& state, int m) const {
  CLASP_CHECK(state.len >= 0 && state.len + m <= config_.max_len, "causal LM: sequence of ",
              state.len + m, " tokens exceeds max_len ", config_.max_len);
  if (state.layers.empty()) {
    state.layers.resize(blocks_.size());
    for (auto& kv : state.layers) {
      kv.k.resize(config_.max_len, config_.dim);
      kv.v.resize(config_.max_len, config_.dim);
    }
  }
  CLASP_CHECK(state.layers.size() == blocks_.size(), "causal LM: decode state of ", state.layers.size(),
              " layers for a decoder of ", blocks_.size());
}

template <typename S>
void CausalLmT<S>::forward_append(const Mat<S>& x, DecodeState& state, Mat<S>& logits) const {
  const int m = static_cast<int>(x.rows());
  CLASP_CHECK(m >= 1 && x.cols() == config_.dim, "causal LM: appending ", x.rows(), "x", x.cols(),
              " to a decoder of width ", config_.dim);
  CLASP_CHECK(x.allFinite(), "causal LM: non-finite input embedding");
  prepare(state, m);
  std::vector<int> pos(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) pos[static_cast<size_t>(i)] = state.len + i;
  typename models::EmbeddingT<S>::Cache unused;
  Mat<S> h, y;
  positions_.forward(pos, h, unused);
  h += x;
  for (size_t l = 0; l < blocks_.size(); ++l) {
    blocks_[l].forward_append(h, state.layers[l], y);
    h.swap(y);
  }
  typename models::LayerNormT<S>::Cache ln;
  ln_f_.forward(h, y, ln);
  head_.apply(y, logits);
  state.len += m;
}

template <typename S>
void CausalLmT<S>::forward_append_rows(const Mat<S>& x, const std::vector<DecodeState*>& states,
                                       Mat<S>& logits) const {
  const size_t B = states.size();
  CLASP_CHECK(B >= 1 && x.rows() == static_cast<Eigen::Index>(B) && x.cols() == config_.dim,
              "causal LM: appending ", x.rows(), "x", x.cols(), " rows to ", B,
              " sequences of a decoder of width ", config_.dim);
  CLASP_CHECK(x.allFinite(), "causal LM: non-finite input embedding");
  std::vector<int> pos(B);
  for (size_t b = 0; b < B; ++b) {
    CLASP_CHECK(states[b] != nullptr, "causal LM: null decode state");
    prepare(*states[b], 1);
    pos[b] = states[b]->len;
  }
  typename models::EmbeddingT<S>::Cache unused;
  Mat<S> h, y;
  positions_.forward(pos, h, unused);
  h += x;
  std::vector<typename models::MultiHeadAttentionT<S>::KvCache*> kvs(B);
  for (size_t l = 0; l < blocks_.size(); ++l) {
    for (size_t b = 0; b < B; ++b) kvs[b] = &states[b]->layers[l];
    blocks_[l].forward_append_rows(h, kvs, y);
    h.swap(y);
  }
  typename models::LayerNormT<S>::Cache ln;
  ln_f_.forward(h, y, ln);
  head_.apply(y, logits);
  for (DecodeState* state : states) ++state->len;
}

template <typename S>
void CausalLmT<S>::backward(const Cache& c, const Mat<S>& dlogits, Mat<S>& dx) {
  Mat<S> d, t;
  head_.backward(c.head, dlogits, d);
  ln_f_.backward(c.ln_f, d, t);
  for (size_t l = blocks_.size(); l-- > 0;) {
    blocks_[l].backward(c.blocks[l], t, d);
    t.swap(d);
  }
  positions_.backward(c.pos, t);
  dx = std::move(t);
}

template <typename S>
void CausalLmT<S>::collect(models::ParamList<S>& out) {
  tokens_.collect(out);
  positions_.collect(out);
  for (auto& b : blocks_) b.collect(out);
  ln_f_.collect(out);
  head_.collect(out);
}

LmBatch make_lm_batch(const std::vector<std::vector<int>>& sentences, int prefix_len) {
  CLASP_CHECK(!sentences.empty(), "LM batch: no sentences");
  CLASP_CHECK(prefix_len >= 0, "LM batch: negative prefix length");
  std::vector<int> lengths;
  for (const auto& s : sentences) {
    CLASP_CHECK(!s.empty(), "LM batch: empty sentence");
    lengths.push_back(prefix_len + static_cast<int>(s.size()) + 1);
  }
  LmBatch b;
  b.layout = models::SeqLayout::from_lengths(lengths);
  const int T = b.layout.max_len;
  b.ids.assign(static_cast<size_t>(b.layout.rows()), kPadToken);
  b.targets.assign(static_cast<size_t>(b.layout.rows()), -1);
  for (size_t i = 0; i < sentences.size(); ++i) {
    const auto& s = sentences[i];
    const size_t row0 = i * static_cast<size_t>(T) + static_cast<size_t>(prefix_len);
    b.ids[row0] = kBosToken;
    for (size_t w = 0; w < s.size(); ++w) {
      b.ids[row0 + w + 1] = s[w];
      b.targets[row0 + w] = s[w];
    }
    b.targets[row0 + s.size()] = kEosToken;
  }
  return b;
}

template <typename S>
S lm_loss(CausalLmT<S>& lm, const LmBatch& batch, bool backward, Rng* dropout_rng) {
  Mat<S> x, logits, dlogits, dx;
  lm.embed(batch.ids, x);
  typename CausalLmT<S>::Cache cache;
  lm.forward(x, batch.layout, logits, cache, dropout_rng);
  models::CrossEntropyCache<S> ce;
  const S loss = models::cross_entropy_forward<S>(logits, batch.targets, -1, ce);
  if (backward) {
    models::cross_entropy_backward<S>(ce, dlogits);
    lm.backward(cache, dlogits, dx);
    lm.embed_backward(batch.ids, dx);
  }
  return loss;
}

template class CausalLmT<float>;
template class CausalLmT<double>;
template float lm_loss<float>(CausalLmT<float>&, const LmBatch&, bool, Rng*);
template double lm_loss<double>(CausalLmT<double>&, const LmBatch&, bool, Rng*);

}  // namespace clasp::caption
