#include "models/policy/policy.h"

#include "models/losses/mse.h"

namespace clasp::policy {

template <typename S>
PolicyT<S>::PolicyT(const std::string& name, const PolicyConfig& c, Rng& rng) : config_(c) {
  CLASP_CHECK(c.z_dim > 0 && c.state_dim > 0 && c.hidden > 0 && c.layers >= 2, "policy ", name,
              ": bad config (z_dim ", c.z_dim, ", state_dim ", c.state_dim, ", hidden ",
              c.hidden, ", layers ", c.layers, ")");
  std::vector<int> dims = {c.z_dim + c.state_dim};
  for (int l = 0; l + 1 < c.layers; ++l) dims.push_back(c.hidden);
  dims.push_back(kActionDim);
  mlp_ = models::MlpT<S>(name + ".mlp", dims, models::Activation::kGelu, rng);
  mlp_.last().weight().value *= S(0.1);  // start with near-zero actions
}

template <typename S>
void PolicyT<S>::forward(const Mat<S>& z, const Mat<S>& states, Mat<S>& actions,
                         Cache& cache) const {
  CLASP_CHECK(z.cols() == config_.z_dim && states.cols() == config_.state_dim &&
                  z.rows() == states.rows() && z.rows() > 0,
              "policy: z is ", z.rows(), "x", z.cols(), " and states ", states.rows(), "x",
              states.cols(), ", expected (N, ", config_.z_dim, ") and (N, ", config_.state_dim,
              ")");
  CLASP_CHECK(z.allFinite() && states.allFinite(), "policy: non-finite input");
  Mat<S> x(z.rows(), z.cols() + states.cols());
  x << z, states;
  mlp_.forward(x, actions, cache.mlp);
}

template <typename S>
void PolicyT<S>::backward(const Cache& cache, const Mat<S>& dactions, Mat<S>* dz) {
  Mat<S> dx;
  mlp_.backward(cache.mlp, dactions, dx);
  if (dz) *dz = dx.leftCols(config_.z_dim);
}

template <typename S>
S policy_loss(PolicyT<S>& policy, const Mat<S>& z, const Mat<S>& states,
              const Mat<S>& target_actions, std::type_identity_t<Mat<S>>* dz) {
  CLASP_CHECK(target_actions.rows() == states.rows() && target_actions.cols() == kActionDim,
              "policy loss: ", target_actions.rows(), "x", target_actions.cols(),
              " targets for ", states.rows(), " states");
  CLASP_CHECK(target_actions.allFinite(), "policy loss: non-finite target action");
  typename PolicyT<S>::Cache cache;
  Mat<S> actions, dactions;
  policy.forward(z, states, actions, cache);
  const S loss = models::mse_loss<S>(actions, target_actions, &dactions);
  policy.backward(cache, dactions, dz);
  return loss;
}

template class PolicyT<float>;
template class PolicyT<double>;
template float policy_loss<float>(PolicyT<float>&, const Mat<float>&, const Mat<float>&,
                                  const Mat<float>&, Mat<float>*);
template double policy_loss<double>(PolicyT<double>&, const Mat<double>&, const Mat<double>&,
                                    const Mat<double>&, Mat<double>*);

}  // namespace clasp::policy
