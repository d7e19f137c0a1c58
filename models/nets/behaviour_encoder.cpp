#include "models/nets/behaviour_encoder.h"

#include "models/layers/positional_encoding.h"

namespace clasp::models {

namespace {
GaussianHeadConfig with_in(GaussianHeadConfig h, int in) {
  h.in_dim = in;
  return h;
}
}  // namespace

template <typename S>
BehaviourEncoderT<S>::BehaviourEncoderT(const std::string& name, const BehaviourEncoderConfig& c,
                                        Rng& rng)
    : config_(c),
      input_(name + ".input", {c.in_dim, c.transformer.d_model, c.transformer.d_model},
             Activation::kGelu, rng),
      cls_(name + ".cls", 1, c.transformer.d_model, false),
      stack_(name + ".tf", c.transformer, rng),
      head_(name + ".head", with_in(c.head, c.transformer.d_model), rng) {
  cls_.init_normal(rng, 1.0);
}

template <typename S>
void BehaviourEncoderT<S>::forward(const Mat<S>& x, const SeqLayout& layout, GaussianOut<S>& out,
                                   Cache& c, Rng* rng) const {
  CLASP_CHECK(x.cols() == config_.in_dim, "behaviour encoder: input width ", x.cols(),
              ", expected ", config_.in_dim);
  CLASP_CHECK(x.rows() == layout.rows() && layout.batch > 0, "behaviour encoder: ", x.rows(),
              " rows for a layout of ", layout.rows());
  c.in_layout = layout;
  std::vector<int> lengths = layout.lengths;
  for (int& n : lengths) ++n;
  c.layout = SeqLayout::from_lengths(lengths);
  c.layout.max_len = layout.max_len + 1;  // keep the padded stride exact
  const int B = layout.batch, T = layout.max_len, T1 = T + 1;
  Mat<S> e, h(B * T1, config_.transformer.d_model), y;
  input_.forward(x, e, c.input);
  for (int b = 0; b < B; ++b) {
    h.row(b * T1) = cls_.value.row(0);
    h.middleRows(b * T1 + 1, T) = e.middleRows(b * T, T);
  }
  positional_encoding_forward(c.layout, h);
  stack_.forward(h, c.layout, false, y, c.stack, rng);
  Mat<S> pooled(B, y.cols());
  for (int b = 0; b < B; ++b) pooled.row(b) = y.row(b * T1);
  head_.forward(pooled, out, c.head);
}

template <typename S>
void BehaviourEncoderT<S>::backward(const Cache& c, const Mat<S>& dmu, const Mat<S>& dsigma,
                                    Mat<S>& dx) {
  Mat<S> dpooled;
  head_.backward(c.head, dmu, dsigma, dpooled);
  const int B = c.in_layout.batch, T = c.in_layout.max_len, T1 = T + 1;
  Mat<S> dy = Mat<S>::Zero(B * T1, dpooled.cols()), dh;
  for (int b = 0; b < B; ++b) dy.row(b * T1) = dpooled.row(b);
  stack_.backward(c.stack, dy, dh);
  Mat<S> de(B * T, dh.cols());
  for (int b = 0; b < B; ++b) {
    cls_.grad.row(0) += dh.row(b * T1);
    de.middleRows(b * T, T) = dh.middleRows(b * T1 + 1, T);
  }
  input_.backward(c.input, de, dx);
}

template <typename S>
void BehaviourEncoderT<S>::backward(const Cache& c, const Mat<S>& dmu, const Mat<S>& dsigma) {
  Mat<S> dx;
  backward(c, dmu, dsigma, dx);
}

template <typename S>
void BehaviourEncoderT<S>::collect(ParamList<S>& out) {
  input_.collect(out);
  out.push_back(&cls_);
  stack_.collect(out);
  head_.collect(out);
}

template class BehaviourEncoderT<float>;
template class BehaviourEncoderT<double>;

}  // namespace clasp::models
