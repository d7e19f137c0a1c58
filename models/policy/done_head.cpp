#include "models/policy/done_head.h"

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
  std::vector<int> dims = {c.z_dim + 2 * c.state_dim};
  for (int l = 0; l + 1 < c.layers; ++l) dims.push_back(c.hidden);
  dims.push_back(1);
  mlp_ = models::MlpT<S>(name + ".mlp", dims, models::Activation::kGelu, rng);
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
  models::Mat<S> x(z.rows(), z.cols() + 2 * D);
  x << z, s0, states;
  mlp_.forward(x, logits, cache.mlp);
}

template <typename S>
void DoneHeadT<S>::backward(const Cache& cache, const models::Mat<S>& dlogits, models::Mat<S>* dz) {
  models::Mat<S> dx;
  mlp_.backward(cache.mlp, dlogits, dx);
  if (dz) *dz = dx.leftCols(config_.z_dim);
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

template class DoneHeadT<float>;
template class DoneHeadT<double>;
template float done_loss<float>(DoneHeadT<float>&, const models::MatF&, const models::MatF&,
                                const models::MatF&, const models::MatF&, models::MatF*);
template double done_loss<double>(DoneHeadT<double>&, const models::MatD&, const models::MatD&,
                                  const models::MatD&, const models::MatD&, models::MatD*);

}  // namespace clasp::policy
