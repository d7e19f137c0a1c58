// Instruction synthesis from Language-Table's templates and synonym lists (rewards/*.py, notes
// section 3), and the inverse: a parser mapping any generated phrasing back to its label.
// One label has many phrasings: this one-to-many relation is what the models must capture.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/rng.h"
#include "common/text.h"
#include "sim/episode.h"

namespace clasp::sim {

/// "red moon": the words every BLOCK_8 reference uses (no colour or shape is unique in BLOCK_8).
std::string block_words(int block);

/// Every phrasing of `label`, deterministic order, no duplicates. Sampling and enumeration use the
/// union of LT's verb lists (e.g. "put the" for absolute locations, "bring the" for block-relative).
std::vector<std::string> all_phrasings(const SemanticLabel& label);
/// One phrasing drawn uniformly from all_phrasings(label).
std::string sample_instruction(const SemanticLabel& label, Rng& rng);

/// Every label the five families can produce for BLOCK_8 (separate-blocks: avoid sets of 1-3
/// named blocks, plus the "group" and "rest" forms).
const std::vector<SemanticLabel>& all_labels();

/// The one text normalisation (common/text.h), shared with the tokenizer.
using clasp::normalise_text;
/// The label whose phrasings contain `text` (after normalise_text), or nullopt.
std::optional<SemanticLabel> parse_instruction(std::string_view text);

}  // namespace clasp::sim
