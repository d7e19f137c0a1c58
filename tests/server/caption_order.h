// Test helper (needs models/caption): a copy of a bundled model file whose heads' "caption" section
// is set as asked (re-ranking in the aligned space on or off, grammar-parsed captions first or
// not), the encoder and every head's tensors
// unchanged, so the tests cover both orders whatever the shipped file's heads say.
#pragma once

#include <string>

#include "models/heads/heads.h"
#include "models/clasp_model.h"

namespace clasp::testing {

inline void write_caption_order_copy(const std::string& bundle, const std::string& out, bool rerank,
                                     double lm_weight = 0.0, bool well_formed_first = false) {
  heads::Heads heads = heads::Heads::load(bundle);
  heads.config.caption = {rerank, lm_weight, well_formed_first};
  heads::save_bundle(models::ClaspModel::load(bundle), heads, out);
}

}  // namespace clasp::testing
