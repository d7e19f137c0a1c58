// The CLIPCap-style mapping network (notes section 9): a behaviour embedding z (B, Dz) becomes K
// prefix embeddings for the frozen decoder.
//   u = z W_in + b_in                (B, K*C), reshaped to K rows of C per sample
//   seq_b = [u_b (K rows); Q (K rows)]   Q: K learned constant tokens (CLIPCap's prefix_const)
//   seq = Block_l(seq) ...            L non-causal pre-LN transformer blocks, no positions
//   prefix_b = LN(seq_b rows K..2K-1)  (K, C): the outputs at the constants' positions
// Output rows are in the batch layout: row b*K + k is prefix token k of sample b.
// Differences from CLIPCap: GELU instead of ReLU in the blocks (the shared block layer), biased
// q/k/v projections, and a final LayerNorm so the prefix lands at the decoder's input scale.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "models/caption/causal_lm.h"

namespace clasp::caption {

struct MapperConfig {
  int z_dim = 0;       // Dz, the behaviour embedding width
  int dim = 64;        // C, must equal the decoder's
  int prefix_len = 10; // K (the paper's value)
  int layers = 2;      // the paper: 8 (sized down for 2 cores)
  int heads = 4;
  int ffn_dim = 128;
};

template <typename S>
class MapperT {
 public:
  struct Cache {
    typename models::LinearT<S>::Cache in;
    std::vector<typename models::TransformerBlockT<S>::Cache> blocks;
    typename models::LayerNormT<S>::Cache ln;
    int batch = 0;
  };

  MapperT() = default;
  MapperT(const std::string& name, const MapperConfig& config, Rng& rng);

  /// z (B, Dz) -> prefix (B*K, C).
  void forward(const Mat<S>& z, Mat<S>& prefix, Cache& cache) const;
  /// dprefix (B*K, C) -> dz (B, Dz); accumulates the mapper's gradients.
  void backward(const Cache& cache, const Mat<S>& dprefix, Mat<S>& dz);

  void collect(models::ParamList<S>& out);
  const MapperConfig& config() const { return config_; }

 private:
  MapperConfig config_;
  models::LinearT<S> in_;
  models::Parameter<S> constants_;  // (K, C)
  std::vector<models::TransformerBlockT<S>> blocks_;
  models::LayerNormT<S> ln_;
};

extern template class MapperT<float>;
extern template class MapperT<double>;
using Mapper = MapperT<float>;

/// The caption loss (prefix tuning): teacher-forced next-token cross-entropy of the decoder on
/// [prefix(z_b); BOS, w_1..w_n] -> [w_1..w_n, EOS], averaged over target tokens. `captions` are
/// token ids without BOS/EOS, one per row of z. Accumulates the mapper's gradients and, when dz
/// is given, writes dL/dz (B, Dz) so the loss can reach the behaviour encoder. The decoder's
/// gradients accumulate too but a frozen decoder never applies them.
template <typename S>
S caption_loss(CausalLmT<S>& lm, MapperT<S>& mapper, const Mat<S>& z,
               const std::vector<std::vector<int>>& captions, std::type_identity_t<Mat<S>>* dz);

}  // namespace clasp::caption
