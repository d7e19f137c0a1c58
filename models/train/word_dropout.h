// Word dropout to <unk> for training texts: the unseen split words some instructions with words the
// train-split vocabulary never saw ("slide", "close to", ...), which encode as <unk>. Replacing a
// random share of the training words by <unk> teaches the text encoder to read the rest of the
// sentence when a word is unknown, instead of meeting <unk> for the first time at test time.
#pragma once

#include <vector>

#include "common/rng.h"

namespace clasp::models {

/// Replaces each word id of `ids` (not <pad>/<bos>/<eos>) by Tokenizer::kUnk with probability p
/// (0 <= p < 1; p == 0 draws nothing from rng, so runs without dropout keep their random stream).
void drop_words_to_unk(std::vector<int>& ids, double p, Rng& rng);

}  // namespace clasp::models
