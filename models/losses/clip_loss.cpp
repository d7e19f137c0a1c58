#include "models/losses/clip_loss.h"

#include <cmath>

namespace clasp::models {

namespace {
// Row-wise softmax of m into p; returns sum_i -log p(i, i).
template <typename S>
S softmax_rows_nll(const Mat<S>& m, Mat<S>& p) {
  p.resize(m.rows(), m.cols());
  S nll = 0;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    const S mx = m.row(i).maxCoeff();
    p.row(i) = (m.row(i).array() - mx).exp();
    const S sum = p.row(i).sum();
    p.row(i) /= sum;
    nll += -(m(i, i) - mx - std::log(sum));
  }
  return nll;
}
}  // namespace

template <typename S>
S clip_loss_forward(const Mat<S>& za, const Mat<S>& zb, S log_scale, ClipLossCache<S>& c) {
  CLASP_CHECK(za.rows() >= zb.rows() && za.cols() == zb.cols() && zb.rows() >= 1,
              "clip loss: shapes (", za.rows(), ",", za.cols(), ") and (", zb.rows(), ",",
              zb.cols(), "): need the same width and at least as many rows on the first side");
  const Eigen::Index n = zb.rows();
  c.za = za;
  c.zb = zb;
  c.scale = std::exp(log_scale);
  c.logits.resize(za.rows(), n);
  c.logits.noalias() = za * zb.transpose();
  c.logits *= c.scale;
  const S a = softmax_rows_nll<S>(Mat<S>(c.logits.topRows(n)), c.p_rows);
  Mat<S> pt;
  const S b = softmax_rows_nll<S>(Mat<S>(c.logits.transpose()), pt);
  c.p_cols = pt.transpose();
  return S(0.5) * (a + b) / static_cast<S>(n);
}

template <typename S>
void clip_loss_backward(const ClipLossCache<S>& c, Mat<S>& dza, Mat<S>& dzb, S& dlog_scale) {
  const Eigen::Index n = c.logits.cols();
  // dL/dlogits = 0.5/N * ((P_rows - I) on the first N rows + (P_cols - I)).
  Mat<S> g = c.p_cols;
  g.topRows(n) += c.p_rows;
  g.topRows(n).diagonal().array() -= S(2);
  g *= S(0.5) / static_cast<S>(n);
  dlog_scale = g.cwiseProduct(c.logits).sum();
  dza.resize(c.za.rows(), c.za.cols());
  dzb.resize(n, c.zb.cols());
  dza.noalias() = (g * c.zb) * c.scale;
  dzb.noalias() = (g.transpose() * c.za) * c.scale;
}

template float clip_loss_forward<float>(const Mat<float>&, const Mat<float>&, float,
                                        ClipLossCache<float>&);
template double clip_loss_forward<double>(const Mat<double>&, const Mat<double>&, double,
                                          ClipLossCache<double>&);
template void clip_loss_backward<float>(const ClipLossCache<float>&, Mat<float>&, Mat<float>&,
                                        float&);
template void clip_loss_backward<double>(const ClipLossCache<double>&, Mat<double>&, Mat<double>&,
                                         double&);

}  // namespace clasp::models
