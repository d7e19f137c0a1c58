// The CLASP alignment network: text encoder + behaviour encoder + a (learnable) CLIP temperature,
// and the alignment objective of one batch, forward and backward, for both variants:
//   distributional: z = mu + eps * sigma on each side (one reparameterised sample, the paper)
//   deterministic:  z = mu (the paper's "CLASP" baseline)
//   loss = CLIP(z_text, z_behaviour; exp(log_scale)) + kl_weight * (KL_text + KL_behaviour)
// With `samples` S > 1 the CLIP term is the mean over S independent samples per side (the same
// objective in expectation, a lower-variance gradient: the sigmas' gradient is a product of the
// noise and the logits' gradient, and one draw mostly carries the noise).
// Row i of the text batch and row i of the behaviour batch are a positive pair. A batch may also
// carry text-only negatives (no behaviour of their own): every behaviour's CLIP softmax over texts
// includes them (clip_loss.h), e.g. near-miss commands it did not achieve (train/text_negatives.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "models/nets/behaviour_encoder.h"
#include "models/nets/text_encoder.h"

namespace clasp::models {

struct ClaspNetConfig {
  TextEncoderConfig text;
  BehaviourEncoderConfig behaviour;
  bool distributional = true;
  double init_temperature = 0.07;  // CLIP's initial tau
  bool learn_temperature = true;
  double max_scale = 100.0;        // CLIP clamps 1/tau at 100
  double kl_weight = 0.0;          // VIB-style KL to N(0, I) per side (0: the paper, no KL)
  int samples = 1;                 // reparameterised samples per side averaged in the CLIP term
};

/// One training batch: B token sequences and B padded step sequences, plus M >= 0 text-only
/// negatives.
template <typename S>
struct ClaspBatch {
  std::vector<std::vector<int>> tokens;           // B
  Mat<S> steps;                                   // (B*T, in_dim)
  SeqLayout layout;                               // of steps
  std::vector<std::vector<int>> negative_tokens;  // M: texts no behaviour of the batch pairs with
};

struct ClaspLosses {
  double total = 0, clip = 0, kl_text = 0, kl_behaviour = 0;
  double extra = 0;        // the weighted extra terms (AuxLoss), 0 without
  double temperature = 0;  // 1 / exp(log_scale)
  double sigma_text = 0, sigma_behaviour = 0;  // mean sigma over the batch and dimensions
};

/// Extra loss terms on the batch's embeddings, for joint training with the auxiliary heads (the
/// paper's total loss b1 L_align + b2 L_caption + b3 L_pi). `terms` gets the samples z_text,
/// z_behaviour (B, D) the alignment loss sees (the first of them with `samples` > 1; the means
/// for the deterministic variant), returns
/// the (already weighted) extra loss and writes its gradients dz_text, dz_behaviour (B, D) (the
/// batch's negative texts are not among them); they
/// flow back into both encoders with the alignment gradients. align_weight is b1 (it scales the
/// CLIP and KL terms; 0 trains the encoders on the extra terms alone).
template <typename S>
struct AuxLoss {
  double align_weight = 1.0;
  std::function<double(const Mat<S>& z_text, const Mat<S>& z_behaviour, Mat<S>& dz_text,
                       Mat<S>& dz_behaviour)>
      terms;
};

template <typename S>
class ClaspNetT {
 public:
  ClaspNetT() = default;
  ClaspNetT(const ClaspNetConfig& config, Rng& rng);

  /// Loss of one batch. `seed` fixes the reparameterisation noise and (when `train`) dropout,
  /// so the same call gives the same value (gradient checks rely on this). With `backward`,
  /// ACCUMULATES every parameter gradient (call zero_grads first).
  ClaspLosses compute(const ClaspBatch<S>& batch, uint64_t seed, bool train, bool backward);
  /// As above, plus the extra terms of `aux` (see AuxLoss); total = b1 (clip + KL) + extra.
  ClaspLosses compute(const ClaspBatch<S>& batch, uint64_t seed, bool train, bool backward,
                      const AuxLoss<S>& aux);

  void collect(ParamList<S>& out);
  /// Clamps the learnable scale to at most max_scale (call after each optimiser step).
  void clamp_scale();

  TextEncoderT<S>& text() { return text_; }
  const TextEncoderT<S>& text() const { return text_; }
  BehaviourEncoderT<S>& behaviour() { return behaviour_; }
  const BehaviourEncoderT<S>& behaviour() const { return behaviour_; }
  Parameter<S>& log_scale() { return log_scale_; }
  const Parameter<S>& log_scale() const { return log_scale_; }
  const ClaspNetConfig& config() const { return config_; }

 private:
  ClaspNetConfig config_;
  TextEncoderT<S> text_;
  BehaviourEncoderT<S> behaviour_;
  Parameter<S> log_scale_;
};

extern template class ClaspNetT<float>;
extern template class ClaspNetT<double>;

}  // namespace clasp::models
