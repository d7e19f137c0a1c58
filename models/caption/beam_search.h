// Decoding a token sequence from any autoregressive model given as a step callback: beam search
// with length normalisation and an n-best list, and greedy decoding. The model is hidden behind
// StepFn so the same search runs on the captioner and on toy models in tests.
//
// Scores. A hypothesis y_1..y_n has log-probability L = sum_i log p(y_i | y_<i) and normalised
// score L / n^alpha (alpha = length_penalty; 0 ranks by raw log-probability, 1 by mean per-token
// log-probability, as CLIPCap's generate_beam does). The end token, when emitted, is part of the
// hypothesis and counts in n. A hypothesis that reaches max_length without the end token is
// returned unfinished.
#pragma once

#include <functional>
#include <vector>

#include "models/core/tensor.h"

namespace clasp::caption {

/// Given P prefixes (the generated tokens so far, possibly empty), write log-probabilities
/// (P, V) of the next token; every row must be a log-softmax (finite or -inf entries).
using StepFn = std::function<void(const std::vector<std::vector<int>>& prefixes,
                                  models::MatF& log_probs)>;

struct BeamOptions {
  int beam_width = 5;         // live hypotheses kept per step
  int max_length = 24;        // tokens generated at most (end token included)
  int end_token = -1;         // id that finishes a hypothesis; -1: none (run to max_length)
  double length_penalty = 1;  // alpha in score = log_prob / length^alpha
  int n_best = 0;             // hypotheses returned; 0 means beam_width
};

struct Hypothesis {
  std::vector<int> tokens;  // generated tokens, end token included when finished
  double log_prob = 0;      // sum of per-token log-probabilities
  double score = 0;         // log_prob / length^alpha
  bool finished = false;    // ended with end_token
};

/// Normalised score of a hypothesis of `length` tokens with total log-probability `log_prob`.
double length_normalised(double log_prob, int length, double length_penalty);

/// Beam search; returns up to n_best hypotheses, best score first (ties: lower token ids first).
/// Finished hypotheses and those cut at max_length compete on the same score.
std::vector<Hypothesis> beam_search(const StepFn& step, const BeamOptions& options);

/// Greedy decoding: the arg-max token at each step until end_token or max_length; the score is
/// the mean per-token log-probability (alpha = 1).
Hypothesis greedy_decode(const StepFn& step, int max_length, int end_token);

}  // namespace clasp::caption
