// The one deterministic rule that assigns each (label, phrasing) to `train` or `unseen`.
// unseen = (a) task/block combinations that never occur in train, or (b) phrasings built from
// held-out words, on any label. docs/simulator.md lists both.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/episode.h"

namespace clasp::sim {

enum class Split : uint8_t { kTrain, kUnseen };
std::string_view split_name(Split s);
/// "train" or "unseen"; throws clasp::Error otherwise.
Split parse_split(std::string_view name);

/// True for combinations held out of train: for each family one pushed block
/// (block2block: red pentagon, absolute: blue cube, relative: green star, block-relative:
/// yellow pentagon, separate: blue moon) and, for block2block and block2block_relative_location,
/// the (pushed, anchor) pairs with anchor == (pushed + 3) mod 8.
bool label_held_out(const SemanticLabel& label);
/// True for phrasings containing a held-out word: the verb "slide", the preposition "close to",
/// the modifier "a little bit", the separate template "separate the", and "diagonally".
bool phrasing_held_out(std::string_view phrasing);
/// train iff neither the label nor the phrasing is held out.
Split split_of(const SemanticLabel& label, std::string_view phrasing);
/// The phrasings of `label` that belong to `split` (for unseen labels: all of them).
std::vector<std::string> split_phrasings(const SemanticLabel& label, Split split);

}  // namespace clasp::sim
