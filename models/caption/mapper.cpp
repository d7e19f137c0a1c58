#include "models/caption/mapper.h"

#include "models/losses/cross_entropy.h"

namespace clasp::caption {

template <typename S>
MapperT<S>::MapperT(const std::string& name, const MapperConfig& c, Rng& rng)
    : config_(c), ln_(name + ".ln", std::max(c.dim, 1)) {
  CLASP_CHECK(c.z_dim > 0 && c.dim > 0 && c.prefix_len > 0 && c.layers >= 1 && c.heads >= 1 &&
                  c.ffn_dim > 0,
              "mapper: bad config (z_dim ", c.z_dim, ", dim ", c.dim, ", K ", c.prefix_len,
              ", layers ", c.layers, ")");
  in_ = models::LinearT<S>(name + ".in", c.z_dim, c.prefix_len * c.dim, rng);
  constants_ = models::Parameter<S>(name + ".constants", c.prefix_len, c.dim, false);
  constants_.init_normal(rng, 1.0);  // CLIPCap: torch.randn
  for (int l = 0; l < c.layers; ++l)
    blocks_.emplace_back(name + ".block" + std::to_string(l), c.dim, c.heads, c.ffn_dim, 0.0,
                         rng);
}

template <typename S>
void MapperT<S>::forward(const Mat<S>& z, Mat<S>& prefix, Cache& c) const {
  const int K = config_.prefix_len, C = config_.dim;
  CLASP_CHECK(z.cols() == config_.z_dim && z.rows() > 0, "mapper: z is ", z.rows(), "x",
              z.cols(), ", expected (B, ", config_.z_dim, ")");
  CLASP_CHECK(z.allFinite(), "mapper: non-finite behaviour embedding");
  const int B = static_cast<int>(z.rows());
  c.batch = B;
  Mat<S> u;
  in_.forward(z, u, c.in);
  // Row-major reshape: row b of u (K*C) is K consecutive C-wide tokens.
  Mat<S> h(2 * K * B, C), y;
  for (int b = 0; b < B; ++b) {
    for (int k = 0; k < K; ++k) h.row(b * 2 * K + k) = u.row(b).segment(k * C, C);
    h.middleRows(b * 2 * K + K, K) = constants_.value;
  }
  const models::SeqLayout layout =
      models::SeqLayout::from_lengths(std::vector<int>(static_cast<size_t>(B), 2 * K));
  c.blocks.resize(blocks_.size());
  for (size_t l = 0; l < blocks_.size(); ++l) {
    blocks_[l].forward(h, layout, /*causal=*/false, y, c.blocks[l], nullptr);
    h.swap(y);
  }
  Mat<S> tail(B * K, C);
  for (int b = 0; b < B; ++b) tail.middleRows(b * K, K) = h.middleRows(b * 2 * K + K, K);
  ln_.forward(tail, prefix, c.ln);
}

template <typename S>
void MapperT<S>::backward(const Cache& c, const Mat<S>& dprefix, Mat<S>& dz) {
  const int K = config_.prefix_len, C = config_.dim, B = c.batch;
  CLASP_ASSERT(dprefix.rows() == B * K && dprefix.cols() == C);
  Mat<S> dtail, dh = Mat<S>::Zero(2 * K * B, C), t;
  ln_.backward(c.ln, dprefix, dtail);
  for (int b = 0; b < B; ++b) dh.middleRows(b * 2 * K + K, K) = dtail.middleRows(b * K, K);
  for (size_t l = blocks_.size(); l-- > 0;) {
    blocks_[l].backward(c.blocks[l], dh, t);
    dh.swap(t);
  }
  Mat<S> du(B, K * C);
  for (int b = 0; b < B; ++b) {
    for (int k = 0; k < K; ++k) du.row(b).segment(k * C, C) = dh.row(b * 2 * K + k);
    constants_.grad += dh.middleRows(b * 2 * K + K, K);
  }
  in_.backward(c.in, du, dz);
}

template <typename S>
void MapperT<S>::collect(models::ParamList<S>& out) {
  in_.collect(out);
  out.push_back(&constants_);
  for (auto& b : blocks_) b.collect(out);
  ln_.collect(out);
}

template <typename S>
S caption_loss(CausalLmT<S>& lm, MapperT<S>& mapper, const Mat<S>& z,
               const std::vector<std::vector<int>>& captions, std::type_identity_t<Mat<S>>* dz) {
  const int K = mapper.config().prefix_len, C = lm.config().dim;
  CLASP_CHECK(mapper.config().dim == C, "caption loss: mapper width ", mapper.config().dim,
              " != decoder width ", C);
  CLASP_CHECK(static_cast<Eigen::Index>(captions.size()) == z.rows(), "caption loss: ",
              captions.size(), " captions for ", z.rows(), " embeddings");
  const LmBatch batch = make_lm_batch(captions, K);
  const int T = batch.layout.max_len, B = batch.layout.batch;
  typename MapperT<S>::Cache mc;
  Mat<S> prefix, x, logits, dlogits, dx;
  mapper.forward(z, prefix, mc);
  lm.embed(batch.ids, x);  // prefix and padding rows embed kPadToken: overwritten / ignored
  for (int b = 0; b < B; ++b) x.middleRows(b * T, K) = prefix.middleRows(b * K, K);
  typename CausalLmT<S>::Cache lc;
  lm.forward(x, batch.layout, logits, lc, nullptr);
  models::CrossEntropyCache<S> ce;
  const S loss = models::cross_entropy_forward<S>(logits, batch.targets, -1, ce);
  models::cross_entropy_backward<S>(ce, dlogits);
  lm.backward(lc, dlogits, dx);
  Mat<S> dprefix(B * K, C), dz_local;
  for (int b = 0; b < B; ++b) dprefix.middleRows(b * K, K) = dx.middleRows(b * T, K);
  mapper.backward(mc, dprefix, dz_local);
  if (dz) *dz = std::move(dz_local);
  return loss;
}

template class MapperT<float>;
template class MapperT<double>;
template float caption_loss<float>(CausalLmT<float>&, MapperT<float>&, const Mat<float>&,
                                   const std::vector<std::vector<int>>&, Mat<float>*);
template double caption_loss<double>(CausalLmT<double>&, MapperT<double>&, const Mat<double>&,
                                     const std::vector<std::vector<int>>&, Mat<double>*);

}  // namespace clasp::caption
