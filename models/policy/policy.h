// The behaviour generator of the paper: a closed-loop policy a_t = pi(z, s_t), a 6-layer MLP on
// the concatenation of an embedding z (a text sample z_l in training, a prior sample or a text
// embedding at run time) and the per-step state s_t. Actions are normalised by
// sim::kOracleMaxStep (the demonstrator's per-step bound), so targets lie in about [-1, 1].
//   x = [z, s_t]                 (N, Dz + Ds)
//   a = MLP(x)                   (N, 2), GELU between the 6 linear layers, no output squashing
// The loss is MSE against the demonstrator's normalised actions (the paper's L_pi).
#pragma once

#include <string>
#include <type_traits>

#include "models/nets/mlp.h"

namespace clasp::policy {

template <typename S>
using Mat = models::Mat<S>;

/// Width of an action (dx, dy).
inline constexpr int kActionDim = 2;

struct PolicyConfig {
  int z_dim = 0;      // Dz
  int state_dim = 0;  // Ds (sim::kStateDim for the true state)
  int hidden = 128;   // width of the 5 hidden layers
  int layers = 6;     // linear layers (the paper: 6)
};

template <typename S>
class PolicyT {
 public:
  struct Cache {
    typename models::MlpT<S>::Cache mlp;
  };

  PolicyT() = default;
  PolicyT(const std::string& name, const PolicyConfig& config, Rng& rng);

  /// z (N, Dz), states (N, Ds) -> normalised actions (N, 2).
  void forward(const Mat<S>& z, const Mat<S>& states, Mat<S>& actions, Cache& cache) const;
  /// dactions (N, 2) -> accumulates parameter gradients; writes dz (N, Dz) when given.
  void backward(const Cache& cache, const Mat<S>& dactions, Mat<S>* dz);

  void collect(models::ParamList<S>& out) { mlp_.collect(out); }
  const PolicyConfig& config() const { return config_; }

 private:
  PolicyConfig config_;
  models::MlpT<S> mlp_;
};

extern template class PolicyT<float>;
extern template class PolicyT<double>;
using Policy = PolicyT<float>;

/// L_pi = mean squared error between pi(z, s) and `target_actions` (N, 2, normalised). z has one
/// row per state row (repeat an episode's z over its steps). Accumulates parameter gradients and
/// writes dL/dz when dz is given.
template <typename S>
S policy_loss(PolicyT<S>& policy, const Mat<S>& z, const Mat<S>& states,
              const Mat<S>& target_actions, std::type_identity_t<Mat<S>>* dz);

}  // namespace clasp::policy
