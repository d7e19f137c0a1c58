// Text encoder (stands in for the paper's frozen CLIP text encoder, trained here from scratch):
// token ids -> embedding + sinusoidal positions -> transformer -> mean over the real tokens ->
// 3-layer MLP head -> Gaussian (mu, sigma). Mean pooling instead of a [CLS] token because it
// trains faster on a corpus this small (every token gets a direct gradient from the loss).
#pragma once

#include <string>
#include <vector>

#include "models/layers/embedding.h"
#include "models/nets/gaussian_head.h"
#include "models/nets/transformer_stack.h"

namespace clasp::models {

struct TextEncoderConfig {
  int vocab = 64;
  TransformerConfig transformer;
  GaussianHeadConfig head;  // head.in_dim is set to transformer.d_model
};

template <typename S>
class TextEncoderT {
 public:
  struct Cache {
    SeqLayout layout;
    typename EmbeddingT<S>::Cache emb;
    typename TransformerStackT<S>::Cache stack;
    typename GaussianHeadT<S>::Cache head;
  };

  TextEncoderT() = default;
  TextEncoderT(const std::string& name, const TextEncoderConfig& config, Rng& rng);

  /// tokens: B sequences of ids (each non-empty, ids < vocab) -> out (B, D) mean and sigma.
  void forward(const std::vector<std::vector<int>>& tokens, GaussianOut<S>& out, Cache& cache,
               Rng* rng) const;
  /// Accumulates parameter gradients from dmu, dsigma (B, D).
  void backward(const Cache& cache, const Mat<S>& dmu, const Mat<S>& dsigma);
  void collect(ParamList<S>& out);
  const TextEncoderConfig& config() const { return config_; }

 private:
  TextEncoderConfig config_;
  EmbeddingT<S> emb_;
  TransformerStackT<S> stack_;
  GaussianHeadT<S> head_;
};

extern template class TextEncoderT<float>;
extern template class TextEncoderT<double>;

}  // namespace clasp::models
