#include "models/nets/transformer_stack.h"

namespace clasp::models {

template <typename S>
TransformerStackT<S>::TransformerStackT(const std::string& name, const TransformerConfig& c,
                                        Rng& rng)
    : ln_(name + ".ln_f", c.d_model) {
  CLASP_CHECK(c.layers >= 0 && c.d_model > 0 && c.ffn > 0, "transformer ", name,
              ": bad sizes");
  for (int i = 0; i < c.layers; ++i)
    blocks_.emplace_back(name + ".block" + std::to_string(i), c.d_model, c.heads, c.ffn,
                         c.dropout, rng);
}

template <typename S>
void TransformerStackT<S>::forward(const Mat<S>& x, const SeqLayout& layout, bool causal,
                                   Mat<S>& y, Cache& c, Rng* rng) const {
  c.blocks.resize(blocks_.size());
  Mat<S> h = x, t;
  for (size_t i = 0; i < blocks_.size(); ++i) {
    blocks_[i].forward(h, layout, causal, t, c.blocks[i], rng);
    h.swap(t);
  }
  ln_.forward(h, y, c.ln);
}

template <typename S>
void TransformerStackT<S>::backward(const Cache& c, const Mat<S>& dy, Mat<S>& dx) {
  Mat<S> g, t;
  ln_.backward(c.ln, dy, g);
  for (size_t i = blocks_.size(); i-- > 0;) {
    blocks_[i].backward(c.blocks[i], g, t);
    g.swap(t);
  }
  dx = std::move(g);
}

template <typename S>
void TransformerStackT<S>::collect(ParamList<S>& out) {
  for (auto& b : blocks_) b.collect(out);
  ln_.collect(out);
}

template class TransformerStackT<float>;
template class TransformerStackT<double>;

}  // namespace clasp::models
