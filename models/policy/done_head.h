// The done head (beyond the paper): a classifier p(done | z, s_0, s_t) that the commanded task is
// complete in state s_t, so that a generated behaviour can stop at the goal instead of pushing on
// until its step budget runs out (rollout.h, StopRule). An MLP on
//   x = [z, s_0, s_t]            (N, Dz + 2 Ds)  ->  one logit (N, 1)
// or, with features "relations", x = [z, s_0, s_t, r(s_0, s_t)]: r holds each block's displacement
// since s_0 and the distance between every pair of blocks at s_t, the quantities the task
// predicates are written in, so the head need not learn them from coordinates.
// With rank k > 0 the head is two towers instead of one MLP: h_z = MLP_z(z) (N, k) and
// [h_s, b] = MLP_s(state inputs) (N, k + 1), logit = h_z . h_s + b: "does this state satisfy
// this command" as a match between a command code and a state code, as CLASP's own alignment.
// trained by binary cross-entropy on the demonstrator's success oracle (rollout.h,
// episode_done_labels). The start state is an input because several task predicates are relative
// to it (a block pushed "left" of where it started, blocks that started joined); the policy
// pi(z, s_t) stays the paper's. It is a network of its own rather than an extra output of the
// policy: sharing the policy's trunk was measured to cost the actions (docs/captioning.md).
#pragma once

#include <string>
#include <type_traits>

#include "models/nets/mlp.h"
#include "sim/state.h"

namespace clasp::policy {

struct DoneHeadConfig {
  bool enabled = false;  // heads files before the done head have none
  int z_dim = 0;         // Dz
  int state_dim = 0;     // Ds
  int hidden = 128;
  int layers = 4;        // linear layers
  std::string features = "state";  // "state": [z, s_0, s_t]; "relations": + relation_features
  int rank = 0;          // 0: one MLP on [z, state inputs]; k > 0: two towers matched in R^k
  // How rollouts use it (StopRule): end after `patience` steps in a row with p >= threshold,
  // holding still during them when `hold` (else acting on).
  double threshold = 0.5;
  int patience = 2;
  bool hold = true;
  // > 0: a firing step also needs the CLASP encoder's agreement (caption::aligned_with_command:
  // cos(z_b of the behaviour so far, z) >= align); 0: the head alone.
  double align = 0;
};

template <typename S>
class DoneHeadT {
 public:
  struct Cache {
    typename models::MlpT<S>::Cache mlp, z_tower;  // z_tower: rank > 0 only (mlp = the state tower)
    models::Mat<S> hz, hs;                         // the towers' outputs (rank > 0)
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

  void collect(models::ParamList<S>& out) {
    if (config_.rank > 0) z_tower_.collect(out);
    mlp_.collect(out);
  }
  const DoneHeadConfig& config() const { return config_; }

 private:
  DoneHeadConfig config_;
  models::MlpT<S> mlp_;      // the one MLP, or (rank > 0) the state tower
  models::MlpT<S> z_tower_;  // rank > 0: the command tower
};

/// Width of relation_features: 2 per block (displacement) + 1 per pair of blocks (distance).
inline constexpr int kRelationDim = 2 * sim::kNumBlocks + sim::kNumBlocks * (sim::kNumBlocks - 1) / 2;
/// Relations between state vectors (sim::state_vector layout; N rows each): per block, s_t's
/// position minus s_0's, then per pair of blocks their distance at s_t, in the state vector's
/// normalised units; 0 where a block involved is off the board (its state entries read 0).
template <typename S>
models::Mat<S> relation_features(const models::Mat<S>& s0, const models::Mat<S>& states);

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
