// The language model that stands in for the paper's frozen GPT-2: a small causal transformer
// decoder over the instruction vocabulary, pre-trained by next-token prediction on the
// instruction corpus and then frozen while the mapper learns to prefix it.
//
//   x (B*T, C)  input embeddings: token embeddings, or a mapper prefix followed by them
//   h = x + P[t]                    learned positions P (max_len, C), as GPT-2
//   h = Block_l(h, causal) ...      L pre-LN transformer blocks (models/layers/transformer_block)
//   logits = LN_f(h) W_out + b_out  (B*T, V)
// Inputs are embeddings rather than ids so that the captioner can prepend K prefix rows; the
// backward pass returns dx (B*T, C) so the caption loss reaches the mapper.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "models/layers/embedding.h"
#include "models/layers/layer_norm.h"
#include "models/layers/linear.h"
#include "models/layers/transformer_block.h"
#include "models/text/tokenizer.h"

namespace clasp::caption {

template <typename S>
using Mat = models::Mat<S>;

/// Special token ids: the models core's Tokenizer (models/text/tokenizer.h) is the vocabulary.
inline constexpr int kPadToken = models::Tokenizer::kPad;
inline constexpr int kUnkToken = models::Tokenizer::kUnk;
inline constexpr int kBosToken = models::Tokenizer::kBos;
inline constexpr int kEosToken = models::Tokenizer::kEos;

struct CausalLmConfig {
  int vocab = 0;      // V, including the special tokens
  int dim = 64;       // C
  int layers = 2;     // L
  int heads = 4;
  int ffn_dim = 128;
  int max_len = 48;   // longest input (prefix + BOS + words) the position table covers
  double dropout = 0.0;
};

template <typename S>
class CausalLmT {
 public:
  struct Cache {
    models::SeqLayout layout;
    typename models::EmbeddingT<S>::Cache pos;
    std::vector<typename models::TransformerBlockT<S>::Cache> blocks;
    typename models::LayerNormT<S>::Cache ln_f;
    typename models::LinearT<S>::Cache head;
  };

  /// Incremental decoding of ONE sequence: every layer's keys and values of the positions
  /// consumed so far (their count is `len`).
  struct DecodeState {
    std::vector<typename models::MultiHeadAttentionT<S>::KvCache> layers;
    int len = 0;
  };

  CausalLmT() = default;
  CausalLmT(const std::string& name, const CausalLmConfig& config, Rng& rng);

  /// ids (N) -> token embeddings (N, C) (no positions); an id outside [0, V) is a caller error.
  void embed(std::span<const int> ids, Mat<S>& x) const;
  /// x (B*T, C) -> logits (B*T, V). rng == nullptr: inference (no dropout).
  void forward(const Mat<S>& x, const models::SeqLayout& layout, Mat<S>& logits, Cache& cache,
               Rng* rng) const;
  /// Inference: x (m, C) holds the next m input embeddings of the sequence in `state`; writes
  /// their logits (m, V), equal to the matching rows of forward() over the whole sequence, and
  /// appends them to the state. Each step costs O(m) rows instead of recomputing the prefix.
  void forward_append(const Mat<S>& x, DecodeState& state, Mat<S>& logits) const;
  /// Inference, one position of each of B sequences: row b of x (B, C) is the next input
  /// embedding of the sequence in *states[b] (B distinct states); writes logits (B, V), row b
  /// equal to forward_append of that row alone, in one (B, C) product per projection (a beam
  /// search step).
  void forward_append_rows(const Mat<S>& x, const std::vector<DecodeState*>& states, Mat<S>& logits) const;
  /// dlogits (B*T, V) -> dx (B*T, C); accumulates into every decoder parameter (a frozen
  /// decoder's gradients are simply never applied).
  void backward(const Cache& cache, const Mat<S>& dlogits, Mat<S>& dx);
  /// Accumulates dx (N, C) of embed(ids) into the token table (for LM pre-training).
  void embed_backward(std::span<const int> ids, const Mat<S>& dx);

  void collect(models::ParamList<S>& out);
  const CausalLmConfig& config() const { return config_; }

 private:
  // Sizes an empty state's caches for a whole sequence (no regrowth while decoding) and checks a
  // used one belongs to this decoder and has room for `m` more positions.
  void prepare(DecodeState& state, int m) const;

  CausalLmConfig config_;
  models::EmbeddingT<S> tokens_, positions_;
  std::vector<models::TransformerBlockT<S>> blocks_;
  models::LayerNormT<S> ln_f_;
  models::LinearT<S> head_;
};

extern template class CausalLmT<float>;
extern template class CausalLmT<double>;
using CausalLm = CausalLmT<float>;

/// A teacher-forced LM batch: sequence b is [BOS, w_1..w_n] with targets [w_1..w_n, EOS],
/// preceded by `prefix_len` rows whose targets are ignored (-1). Rows are in the batch layout.
struct LmBatch {
  models::SeqLayout layout;  // lengths prefix_len + n_b + 1
  std::vector<int> ids;      // (B*T) input token ids; the prefix and padding rows hold kPadToken
  std::vector<int> targets;  // (B*T) next-token targets or -1
};
/// Builds the batch for `sentences` (token ids without BOS/EOS); each must be non-empty.
LmBatch make_lm_batch(const std::vector<std::vector<int>>& sentences, int prefix_len);

/// Language-modelling loss of the decoder alone (prefix_len 0): mean next-token cross-entropy.
/// With `backward`, accumulates gradients into every parameter (tokens included).
template <typename S>
S lm_loss(CausalLmT<S>& lm, const LmBatch& batch, bool backward, Rng* dropout_rng);

}  // namespace clasp::caption
