#include "models/nets/text_encoder.h"

#include "models/layers/positional_encoding.h"
#include "models/text/tokenizer.h"

namespace clasp::models {

namespace {
GaussianHeadConfig with_in(GaussianHeadConfig h, int in) {
  h.in_dim = in;
  return h;
}
}  // namespace

template <typename S>
TextEncoderT<S>::TextEncoderT(const std::string& name, const TextEncoderConfig& c, Rng& rng)
    : config_(c),
      emb_(name + ".tok", c.vocab, c.transformer.d_model, rng, 1.0),
      stack_(name + ".tf", c.transformer, rng),
      head_(name + ".head", with_in(c.head, c.transformer.d_model), rng) {}

template <typename S>
void TextEncoderT<S>::forward(const std::vector<std::vector<int>>& tokens, GaussianOut<S>& out,
                              Cache& c, Rng* rng) const {
  CLASP_CHECK(!tokens.empty(), "text encoder: empty batch");
  std::vector<int> lengths;
  for (const auto& t : tokens) lengths.push_back(static_cast<int>(t.size()));
  c.layout = SeqLayout::from_lengths(lengths);
  const int T = c.layout.max_len, B = c.layout.batch;
  std::vector<int> ids(static_cast<size_t>(B * T), Tokenizer::kPad);
  for (int b = 0; b < B; ++b)
    std::copy(tokens[b].begin(), tokens[b].end(), ids.begin() + b * T);
  Mat<S> x, h;
  emb_.forward(ids, x, c.emb);
  positional_encoding_forward(c.layout, x);
  stack_.forward(x, c.layout, false, h, c.stack, rng);
  Mat<S> pooled = Mat<S>::Zero(B, h.cols());
  for (int b = 0; b < B; ++b)
    pooled.row(b) = h.middleRows(b * T, c.layout.lengths[b]).colwise().mean();
  head_.forward(pooled, out, c.head);
}

template <typename S>
void TextEncoderT<S>::backward(const Cache& c, const Mat<S>& dmu, const Mat<S>& dsigma) {
  Mat<S> dpooled;
  head_.backward(c.head, dmu, dsigma, dpooled);
  const int T = c.layout.max_len, B = c.layout.batch;
  Mat<S> dh = Mat<S>::Zero(B * T, dpooled.cols()), dx;
  for (int b = 0; b < B; ++b) {
    const int len = c.layout.lengths[b];
    dh.middleRows(b * T, len).rowwise() = dpooled.row(b) / static_cast<S>(len);
  }
  stack_.backward(c.stack, dh, dx);
  emb_.backward(c.emb, dx);
}

template <typename S>
void TextEncoderT<S>::collect(ParamList<S>& out) {
  emb_.collect(out);
  stack_.collect(out);
  head_.collect(out);
}

template class TextEncoderT<float>;
template class TextEncoderT<double>;

}  // namespace clasp::models
