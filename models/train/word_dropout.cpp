#include "models/train/word_dropout.h"

#include "common/error.h"
#include "models/text/tokenizer.h"

namespace clasp::models {

void drop_words_to_unk(std::vector<int>& ids, double p, Rng& rng) {
  CLASP_CHECK(p >= 0 && p < 1, "word dropout probability must be in [0, 1), got ", p);
  if (p == 0) return;
  for (int& id : ids) {
    if (id == Tokenizer::kPad || id == Tokenizer::kBos || id == Tokenizer::kEos) continue;
    if (rng.uniform() < p) id = Tokenizer::kUnk;
  }
}

}  // namespace clasp::models
