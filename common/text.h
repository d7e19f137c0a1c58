// Text normalisation shared by everything that compares instructions: the tokenizer that feeds
// the text encoder and the instruction parser that judges captions must agree exactly.
#pragma once

#include <string>
#include <string_view>

namespace clasp {

/// Lower-cases ASCII letters, keeps digits, turns every run of other characters (punctuation,
/// spaces) into one space, and trims: "Push the  red-moon!" -> "push the red moon".
std::string normalise_text(std::string_view text);

}  // namespace clasp
