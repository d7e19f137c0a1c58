#include "models/policy/done_head.h"

#include <cmath>

#include "models/losses/bce.h"

namespace clasp::policy {

template <typename S>
DoneHeadT<S>::DoneHeadT(const std::string& name, const DoneHeadConfig& c, Rng& rng) : config_(c) {
  CLASP_CHECK(c.z_dim > 0 && c.state_dim > 0 && c.hidden > 0 && c.layers >= 2, "done head ", name,
              ": bad config (z_dim ", c.z_dim, ", state_dim ", c.state_dim, ", hidden ", c.hidden,
              ", layers ", c.layers, ")");
  CLASP_CHECK(c.threshold > 0 && c.threshold < 1 && c.patience >= 1, "done head ", name,
              ": threshold must be in (0, 1) and patience >= 1 (got ", c.threshold, ", ",
              c.patience, ")");
  CLASP_CHECK(c.features == "state" || c.features == "relations", "done head ", name,
              ": features must be \"state\" or \"relations\", got \"", c.features, "\"");
  CLASP_CHECK(c.features == "state" || c.state_dim == sim::kStateDim, "done head ", name,
              ": relation features need sim::state_vector states (width ", sim::kStateDim, ")");
  CLASP_CHECK(c.rank >= 0, "done head ", name, ": rank must be >= 0, got ", c.rank);
  const int state_in = 2 * c.state_dim + (c.features == "relations" ? kRelationDim : 0);
  auto dims = [&](int in, int out) {
    std::vector<int> d = {in};
    for (int l = 0; l + 1 < c.layers; ++l) d.push_back(c.hidden);
    d.push_back(out);
    return d;
  };
  if (c.rank == 0) {
    mlp_ = models::MlpT<S>(name + ".mlp", dims(c.z_dim + state_in, 1), models::Activation::kGelu, rng);
  } else {
    z_tower_ = models::MlpT<S>(name + ".z", dims(c.z_dim, c.rank), models::Activation::kGelu, rng);
    mlp_ = models::MlpT<S>(name + ".s", dims(state_in, c.rank + 1), models::Activation::kGelu, rng);
  }
}

template <typename S>
void DoneHeadT<S>::forward(const models::Mat<S>& z, const models::Mat<S>& s0,
                           const models::Mat<S>& states, models::Mat<S>& logits,
                           Cache& cache) const {
  const int D = config_.state_dim;
  CLASP_CHECK(z.cols() == config_.z_dim && s0.cols() == D && states.cols() == D &&
                  z.rows() == states.rows() && s0.rows() == states.rows() && z.rows() > 0,
              "done head: z ", z.rows(), "x", z.cols(), ", s0 ", s0.rows(), "x", s0.cols(),
              ", states ", states.rows(), "x", states.cols(), "; expected (N, ", config_.z_dim,
              ") and (N, ", D, ") twice");
  CLASP_CHECK(z.allFinite() && s0.allFinite() && states.allFinite(), "done head: non-finite input");
  const bool relations = config_.features == "relations";
  const Eigen::Index zc = config_.rank > 0 ? 0 : z.cols();  // one MLP: z is part of its input
  models::Mat<S> x(z.rows(), zc + 2 * D + (relations ? kRelationDim : 0));
  if (zc > 0) x.leftCols(zc) = z;
  x.middleCols(zc, D) = s0;
  x.middleCols(zc + D, D) = states;
  if (relations) x.rightCols(kRelationDim) = relation_features<S>(s0, states);
  if (config_.rank == 0) {
    mlp_.forward(x, logits, cache.mlp);
    return;
  }
  const int k = config_.rank;
  z_tower_.forward(z, cache.hz, cache.z_tower);
  mlp_.forward(x, cache.hs, cache.mlp);
  logits = (cache.hz.array() * cache.hs.leftCols(k).array()).rowwise().sum().matrix() +
           cache.hs.col(k);
}

template <typename S>
void DoneHeadT<S>::backward(const Cache& cache, const models::Mat<S>& dlogits, models::Mat<S>* dz) {
  models::Mat<S> dx;
  if (config_.rank == 0) {
    mlp_.backward(cache.mlp, dlogits, dx);
    if (dz) *dz = dx.leftCols(config_.z_dim);
    return;
  }
  const int k = config_.rank;
  const auto g = dlogits.col(0).array();
  models::Mat<S> dhs(cache.hs.rows(), k + 1), dhz(cache.hz.rows(), k);
  dhs.leftCols(k) = (cache.hz.array().colwise() * g).matrix();
  dhs.col(k) = dlogits.col(0);
  dhz = (cache.hs.leftCols(k).array().colwise() * g).matrix();
  mlp_.backward(cache.mlp, dhs, dx);
  models::Mat<S> dzz;
  z_tower_.backward(cache.z_tower, dhz, dzz);
  if (dz) *dz = dzz;
}

template <typename S>
double DoneHeadT<S>::probability(const models::Mat<S>& z, const models::Mat<S>& s0,
                                 const models::Mat<S>& state) const {
  CLASP_CHECK(z.rows() == 1, "done head: one state at a time, got ", z.rows(), " rows");
  Cache cache;
  models::Mat<S> logit;
  forward(z, s0, state, logit, cache);
  return static_cast<double>(models::sigmoid<S>(logit)(0, 0));
}

template <typename S>
S done_loss(DoneHeadT<S>& head, const models::Mat<S>& z, const models::Mat<S>& s0,
            const models::Mat<S>& states, const models::Mat<S>& targets,
            std::type_identity_t<models::Mat<S>>* dz) {
  CLASP_CHECK(targets.rows() == states.rows() && targets.cols() == 1, "done loss: ",
              targets.rows(), "x", targets.cols(), " targets for ", states.rows(), " states");
  typename DoneHeadT<S>::Cache cache;
  models::Mat<S> logits, dlogits;
  head.forward(z, s0, states, logits, cache);
  const S loss = models::bce_with_logits_loss<S>(logits, targets, &dlogits);
  head.backward(cache, dlogits, dz);
  return loss;
}

template <typename S>
models::Mat<S> relation_features(const models::Mat<S>& s0, const models::Mat<S>& states) {
  constexpr int B = sim::kNumBlocks, P = sim::kPerBlockDim;
  CLASP_CHECK(s0.cols() == sim::kStateDim && states.cols() == sim::kStateDim &&
                  s0.rows() == states.rows(),
              "relation features: (N, ", sim::kStateDim, ") state vectors expected, got ",
              s0.rows(), "x", s0.cols(), " and ", states.rows(), "x", states.cols());
  models::Mat<S> r = models::Mat<S>::Zero(states.rows(), kRelationDim);
  for (Eigen::Index n = 0; n < states.rows(); ++n) {
    auto visible = [&](const models::Mat<S>& m, int b) { return m(n, b * P + 4) > S(0.5); };
    for (int b = 0; b < B; ++b)
      if (visible(s0, b) && visible(states, b))
        for (int k = 0; k < 2; ++k) r(n, 2 * b + k) = states(n, b * P + k) - s0(n, b * P + k);
    int col = 2 * B;
    for (int a = 0; a < B; ++a)
      for (int b = a + 1; b < B; ++b, ++col)
        if (visible(states, a) && visible(states, b))
          r(n, col) = std::hypot(states(n, a * P) - states(n, b * P),
                                 states(n, a * P + 1) - states(n, b * P + 1));
  }
  return r;
}

template models::MatF relation_features<float>(const models::MatF&, const models::MatF&);
template models::MatD relation_features<double>(const models::MatD&, const models::MatD&);
template class DoneHeadT<float>;
template class DoneHeadT<double>;
template float done_loss<float>(DoneHeadT<float>&, const models::MatF&, const models::MatF&,
                                const models::MatF&, const models::MatF&, models::MatF*);
template double done_loss<double>(DoneHeadT<double>&, const models::MatD&, const models::MatD&,
                                  const models::MatD&, const models::MatD&, models::MatD*);

}  // namespace clasp::policy
