// Behaviour encoder: per-step inputs (frame features ++ normalised action) -> 2-layer MLP to
// d_model -> a learned [CLS] row prepended -> sinusoidal positions -> transformer -> the [CLS]
// output -> 3-layer MLP head -> Gaussian (mu, sigma).
// Input x is packed (B*T, in_dim) in the batch layout with `lengths` real steps per sequence;
// inside, each sequence grows by one row (the CLS at position 0): (B*(T+1), d_model).
#pragma once

#include <string>
#include <vector>

#include "models/nets/gaussian_head.h"
#include "models/nets/mlp.h"
#include "models/nets/transformer_stack.h"

namespace clasp::models {

struct BehaviourEncoderConfig {
  int in_dim = 44;  // feature_dim + 2 (action)
  TransformerConfig transformer;
  GaussianHeadConfig head;  // head.in_dim is set to transformer.d_model
};

template <typename S>
class BehaviourEncoderT {
 public:
  struct Cache {
    SeqLayout in_layout, layout;  // steps only; with the CLS row
    typename MlpT<S>::Cache input;
    typename TransformerStackT<S>::Cache stack;
    typename GaussianHeadT<S>::Cache head;
  };

  BehaviourEncoderT() = default;
  BehaviourEncoderT(const std::string& name, const BehaviourEncoderConfig& config, Rng& rng);

  /// x (B*T, in_dim) padded steps, layout of the steps -> out (B, D).
  void forward(const Mat<S>& x, const SeqLayout& layout, GaussianOut<S>& out, Cache& cache,
               Rng* rng) const;
  /// Accumulates parameter gradients; returns nothing for the (data) input.
  void backward(const Cache& cache, const Mat<S>& dmu, const Mat<S>& dsigma);
  /// As backward, also writing dx (B*T, in_dim) (for gradient checks of the input path).
  void backward(const Cache& cache, const Mat<S>& dmu, const Mat<S>& dsigma, Mat<S>& dx);
  void collect(ParamList<S>& out);
  const BehaviourEncoderConfig& config() const { return config_; }

 private:
  BehaviourEncoderConfig config_;
  MlpT<S> input_;
  Parameter<S> cls_;
  TransformerStackT<S> stack_;
  GaussianHeadT<S> head_;
};

extern template class BehaviourEncoderT<float>;
extern template class BehaviourEncoderT<double>;

}  // namespace clasp::models
