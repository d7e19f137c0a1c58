#include "models/prior/real_nvp.h"

#include <cmath>
#include <numbers>

#include "models/losses/gaussian.h"

namespace clasp::prior {

template <typename S>
RealNvpT<S>::RealNvpT(const std::string& name, const RealNvpConfig& c, Rng& rng) : config_(c) {
  CLASP_CHECK(c.dim >= 2 && c.cond_dim >= 0 && c.couplings >= 1 && c.hidden > 0 &&
                  c.hidden_layers >= 1,
              "RealNVP ", name, ": bad config (dim ", c.dim, ", cond ", c.cond_dim,
              ", couplings ", c.couplings, ", hidden ", c.hidden, ")");
  for (int l = 0; l < c.couplings; ++l) {
    Coupling cp;
    cp.kept_first = l % 2 == 0;
    cp.kept = cp.kept_first ? c.dim / 2 : c.dim - c.dim / 2;
    const int transformed = c.dim - cp.kept;
    std::vector<int> dims = {cp.kept + c.cond_dim};
    for (int h = 0; h < c.hidden_layers; ++h) dims.push_back(c.hidden);
    dims.push_back(transformed);
    const std::string base = name + ".coupling" + std::to_string(l);
    cp.s_net = models::MlpT<S>(base + ".s", dims, models::Activation::kGelu, rng);
    cp.t_net = models::MlpT<S>(base + ".t", dims, models::Activation::kGelu, rng);
    // Start near the identity map so early training sees the base density, not a random warp.
    cp.s_net.last().weight().value *= S(0.1);
    cp.t_net.last().weight().value *= S(0.1);
    layers_.push_back(std::move(cp));
  }
  if (c.standardise) {  // identity until init_standardisation
    shift_ = models::Parameter<S>(name + ".standardise.shift", 1, c.dim, false);
    log_scale_ = models::Parameter<S>(name + ".standardise.log_scale", 1, c.dim, false);
  }
}

template <typename S>
void RealNvpT<S>::init_standardisation(const Mat<S>& z) {
  CLASP_CHECK(config_.standardise, "RealNVP: init_standardisation without standardise");
  CLASP_CHECK(z.rows() >= 2 && z.cols() == config_.dim && z.allFinite(),
              "RealNVP init_standardisation: need >= 2 finite rows of width ", config_.dim);
  const Mat<S> mean = z.colwise().mean();
  const Mat<S> centred = z.rowwise() - mean.row(0);
  const Mat<S> var = centred.array().square().colwise().sum() / static_cast<S>(z.rows() - 1);
  shift_.value = mean;
  log_scale_.value = var.array().sqrt().max(S(1e-6)).log().matrix();
}

template <typename S>
void RealNvpT<S>::check_inputs(const Mat<S>& x, const Mat<S>& cond, const char* what) const {
  CLASP_CHECK(x.cols() == config_.dim && x.rows() > 0, "RealNVP ", what, ": input is ", x.rows(),
              "x", x.cols(), ", expected (N, ", config_.dim, ")");
  CLASP_CHECK(cond.rows() == x.rows() && cond.cols() == config_.cond_dim, "RealNVP ", what,
              ": condition is ", cond.rows(), "x", cond.cols(), ", expected (", x.rows(), ", ",
              config_.cond_dim, ")");
  CLASP_CHECK(x.allFinite() && cond.allFinite(), "RealNVP ", what, ": non-finite input");
}

template <typename S>
Mat<S> RealNvpT<S>::net_input(const Coupling& c, const Mat<S>& x, const Mat<S>& cond) const {
  Mat<S> h(x.rows(), c.kept + config_.cond_dim);
  h.leftCols(c.kept) = c.kept_first ? x.leftCols(c.kept) : x.rightCols(c.kept);
  if (config_.cond_dim) h.rightCols(config_.cond_dim) = cond;
  return h;
}

template <typename S>
void RealNvpT<S>::forward(const Mat<S>& z, const Mat<S>& cond, Mat<S>& g, ColVec<S>& log_det,
                          Cache& cache) const {
  check_inputs(z, cond, "forward");
  const int D = config_.dim;
  cache.rows = static_cast<int>(z.rows());
  cache.layers.resize(layers_.size());
  log_det = ColVec<S>::Zero(z.rows());
  Mat<S> x = z, s_pre;
  if (config_.standardise) {
    cache.centred = z.rowwise() - shift_.value.row(0);
    x = (cache.centred.array().rowwise() * (-log_scale_.value.array()).exp().row(0)).matrix();
    log_det.setConstant(-log_scale_.value.sum());
  }
  for (size_t l = 0; l < layers_.size(); ++l) {
    const Coupling& cp = layers_[l];
    CouplingCache& lc = cache.layers[l];
    const int nb = D - cp.kept;
    const Mat<S> h = net_input(cp, x, cond);
    cp.s_net.forward(h, s_pre, lc.s_net);
    lc.s = s_pre.array().tanh().matrix();
    cp.t_net.forward(h, lc.t, lc.t_net);
    lc.b = cp.kept_first ? Mat<S>(x.rightCols(nb)) : Mat<S>(x.leftCols(nb));
    const Mat<S> y_b = (lc.b.array() * lc.s.array().exp() + lc.t.array()).matrix();
    if (cp.kept_first) x.rightCols(nb) = y_b;
    else x.leftCols(nb) = y_b;
    log_det += lc.s.rowwise().sum();
  }
  g = std::move(x);
}

template <typename S>
void RealNvpT<S>::backward(const Cache& cache, const Mat<S>& dg, const ColVec<S>& dlog_det,
                           Mat<S>* dz, Mat<S>* dcond) {
  const int D = config_.dim;
  CLASP_ASSERT(dg.rows() == cache.rows && dg.cols() == D && dlog_det.size() == cache.rows);
  Mat<S> dx = dg, dcond_acc = Mat<S>::Zero(cache.rows, config_.cond_dim), dh_s, dh_t;
  for (size_t l = layers_.size(); l-- > 0;) {
    Coupling& cp = layers_[l];
    const CouplingCache& lc = cache.layers[l];
    const int nb = D - cp.kept;
    const Mat<S> dy_b = cp.kept_first ? Mat<S>(dx.rightCols(nb)) : Mat<S>(dx.leftCols(nb));
    const auto es = lc.s.array().exp();
    const Mat<S> db = (dy_b.array() * es).matrix();
    // d/ds of (b e^s + t) and of log_det = sum(s); then through tanh.
    Mat<S> ds = (dy_b.array() * lc.b.array() * es).matrix();
    ds.colwise() += dlog_det;
    const Mat<S> ds_pre = (ds.array() * (S(1) - lc.s.array().square())).matrix();
    cp.s_net.backward(lc.s_net, ds_pre, dh_s);
    cp.t_net.backward(lc.t_net, dy_b, dh_t);
    const Mat<S> dh = dh_s + dh_t;  // (N, |a| + Dc)
    if (cp.kept_first) {
      dx.rightCols(nb) = db;
      dx.leftCols(cp.kept) += dh.leftCols(cp.kept);
    } else {
      dx.leftCols(nb) = db;
      dx.rightCols(cp.kept) += dh.leftCols(cp.kept);
    }
    if (config_.cond_dim) dcond_acc += dh.rightCols(config_.cond_dim);
  }
  if (config_.standardise) {  // x = (z - shift) e^{-log_scale}, log_det -= sum(log_scale)
    const Mat<S> inv = (-log_scale_.value.array()).exp().matrix();           // (1, D)
    // dL/d(z - shift)
    const Mat<S> dx_scaled = (dx.array().rowwise() * inv.array().row(0)).matrix();
    shift_.grad -= dx_scaled.colwise().sum();
    log_scale_.grad -= (dx_scaled.array() * cache.centred.array()).matrix().colwise().sum();
    log_scale_.grad.array() -= dlog_det.sum();
    dx = dx_scaled;
  }
  if (dz) *dz = std::move(dx);
  if (dcond) *dcond = std::move(dcond_acc);
}

template <typename S>
void RealNvpT<S>::inverse(const Mat<S>& g, const Mat<S>& cond, Mat<S>& z) const {
  check_inputs(g, cond, "inverse");
  const int D = config_.dim;
  Mat<S> x = g, s_pre, t;
  typename models::MlpT<S>::Cache unused;
  for (size_t l = layers_.size(); l-- > 0;) {
    const Coupling& cp = layers_[l];
    const int nb = D - cp.kept;
    // The kept part passes through unchanged, so the nets see exactly their forward input.
    const Mat<S> h = net_input(cp, x, cond);
    cp.s_net.forward(h, s_pre, unused);
    cp.t_net.forward(h, t, unused);
    const Mat<S> y_b = cp.kept_first ? Mat<S>(x.rightCols(nb)) : Mat<S>(x.leftCols(nb));
    const Mat<S> b = ((y_b - t).array() * (-s_pre.array().tanh()).exp()).matrix();
    if (cp.kept_first) x.rightCols(nb) = b;
    else x.leftCols(nb) = b;
  }
  if (config_.standardise)
    x = ((x.array().rowwise() * log_scale_.value.array().exp().row(0)).rowwise() +
         shift_.value.array().row(0)).matrix();
  z = std::move(x);
}

template <typename S>
ColVec<S> RealNvpT<S>::log_prob(const Mat<S>& z, const Mat<S>& cond) const {
  Mat<S> g;
  ColVec<S> ld;
  Cache c;
  forward(z, cond, g, ld, c);
  const S log_norm = S(0.5) * static_cast<S>(config_.dim) * std::log(S(2) * std::numbers::pi_v<S>);
  return (ld.array() - S(0.5) * g.rowwise().squaredNorm().array() - log_norm).matrix();
}

template <typename S>
Mat<S> RealNvpT<S>::sample(const Mat<S>& cond, Rng& rng, double temperature) const {
  CLASP_CHECK(cond.rows() > 0, "RealNVP sample: no conditions");
  CLASP_CHECK(temperature > 0, "RealNVP sample: temperature must be > 0, got ", temperature);
  const Mat<S> g =
      models::standard_normal<S>(cond.rows(), config_.dim, rng) * static_cast<S>(temperature);
  Mat<S> z;
  inverse(g, cond, z);
  return z;
}

template <typename S>
void RealNvpT<S>::collect(models::ParamList<S>& out) {
  if (config_.standardise) {  // files without the layer list exactly the couplings, as before
    out.push_back(&shift_);
    out.push_back(&log_scale_);
  }
  for (auto& cp : layers_) {
    cp.s_net.collect(out);
    cp.t_net.collect(out);
  }
}

template <typename S>
S nll_loss(RealNvpT<S>& flow, const Mat<S>& z, const Mat<S>& cond,
           std::type_identity_t<Mat<S>>* dz) {
  Mat<S> g;
  ColVec<S> ld;
  typename RealNvpT<S>::Cache c;
  flow.forward(z, cond, g, ld, c);
  const S n = static_cast<S>(z.rows());
  const S log_norm =
      S(0.5) * static_cast<S>(flow.config().dim) * std::log(S(2) * std::numbers::pi_v<S>);
  const S loss = (S(0.5) * g.rowwise().squaredNorm().array() - ld.array()).sum() / n + log_norm;
  const Mat<S> dg = g / n;
  const ColVec<S> dld = ColVec<S>::Constant(z.rows(), -S(1) / n);
  flow.backward(c, dg, dld, dz, nullptr);
  return loss;
}

template class RealNvpT<float>;
template class RealNvpT<double>;
template float nll_loss<float>(RealNvpT<float>&, const Mat<float>&, const Mat<float>&,
                               Mat<float>*);
template double nll_loss<double>(RealNvpT<double>&, const Mat<double>&, const Mat<double>&,
                                 Mat<double>*);

}  // namespace clasp::prior
