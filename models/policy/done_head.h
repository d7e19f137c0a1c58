// The done head (beyond the paper): a classifier p(done | z, s_0, s_t) that the commanded task is
// complete in state s_t, so that a generated behaviour can stop at the goal instead of pushing on
// until its step budget runs out (rollout.h, StopRule). An MLP on
//   x = [z, s_0, s_t]            (N, Dz + 2 Ds)  ->  one logit (N, 1)
// trained by binary cross-entropy on the demonstrator's success oracle (rollout.h,
// episode_done_labels). The start state is an input because several task predicates are relative
// to it (a block pushed "left" of where it started, blocks that started joined); the policy
// pi(z, s_t) stays the paper's. It is a network of its own rather than an extra output of the
// policy: sharing the policy's trunk was measured to cost the actions (docs/captioning.md).
#pragma once

#include <string>
#include <type_traits>

#include "models/nets/mlp.h"

namespace clasp::policy {

struct DoneHeadConfig {
  bool enabled = false;  // heads files before the done head have none
  int z_dim = 0;         // Dz
  int state_dim = 0;     // Ds
  int hidden = 128;
  int layers = 4;        // linear layers
  // How rollouts use it (StopRule): end after `patience` steps in a row with p >= threshold,
  // holding still during them when `hold` (else acting on).
  double threshold = 0.5;
  int patience = 2;
  bool hold = true;
};

template <typename S>
class DoneHeadT {
 public:
  struct Cache {
    typename models::MlpT<S>::Cache mlp;
  };

  DoneHeadT() = default;
  DoneHeadT(const std::string& name, const DoneHeadConfig& config, Rng& rng);

  /// z (N, Dz), s0 and states (N, Ds) -> logits of p(done) (N, 1). Bad shapes or non-finite
  /// input -> clasp::Error.
  void forward(const models::Mat<S>& z, const models::Mat<S>& s0, const models::Mat<S>& states,
               models::Mat<S>& logits, Cache& cache) const;
  /// dlogits (N, 1) -> accumulates parameter gradients; writes dz (N, Dz) when given.
  void backward(const Cache& cache, const models::Mat<S>& dlogits, models::Mat<S>* dz);
  /// p(done) for one state (the rollout's question).
  double probability(const models::Mat<S>& z, const models::Mat<S>& s0,
                     const models::Mat<S>& state) const;

  void collect(models::ParamList<S>& out) { mlp_.collect(out); }
  const DoneHeadConfig& config() const { return config_; }

 private:
  DoneHeadConfig config_;
  models::MlpT<S> mlp_;
};

extern template class DoneHeadT<float>;
extern template class DoneHeadT<double>;
using DoneHead = DoneHeadT<float>;

/// BCE of the head's logits against `targets` (N, 1) in {0, 1} (1: the task holds in that state);
/// accumulates parameter gradients and writes dL/dz when dz is given.
template <typename S>
S done_loss(DoneHeadT<S>& head, const models::Mat<S>& z, const models::Mat<S>& s0,
            const models::Mat<S>& states, const models::Mat<S>& targets,
            std::type_identity_t<models::Mat<S>>* dz);

}  // namespace clasp::policy
