// Word-level tokenizer for instructions. Text is normalised as the paper does before CLIP, by
// common/text.h (the instruction parser's normalisation too): lower case, every character that is
// not a letter or digit becomes a space, runs of spaces collapse, ends are trimmed. The vocabulary is built from the training split's phrasings; words never seen
// map to <unk>, so any user text encodes. Ids 0..3 are reserved: <pad>, <unk>, <bos>, <eos>.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace clasp::models {

class Tokenizer {
 public:
  static constexpr int kPad = 0, kUnk = 1, kBos = 2, kEos = 3;
  static constexpr int kNumSpecial = 4;

  Tokenizer();
  /// Vocabulary of every word in `texts` occurring at least `min_count` times, ordered by
  /// descending count then alphabetically (deterministic).
  static Tokenizer build(std::span<const std::string> texts, int min_count = 1);

  /// clasp::normalise_text: "Push the RED moon,  to the left!" -> "push the red moon to the left".
  static std::string normalize(std::string_view text);
  /// Normalised words -> ids, optionally wrapped in <bos> ... <eos>; truncated to max_tokens
  /// (including bos/eos) when max_tokens > 0. Text with no word at all -> clasp::Error.
  std::vector<int> encode(std::string_view text, bool bos = true, bool eos = true,
                          int max_tokens = 0) const;
  /// ids -> words joined by spaces; <pad>/<bos>/<eos> are skipped, <unk> shown; out-of-range ids -> clasp::Error.
  std::string decode(std::span<const int> ids) const;

  int size() const { return static_cast<int>(words_.size()); }
  int id(std::string_view word) const;  // kUnk if unknown
  const std::string& word(int id) const;

  nlohmann::json to_json() const;
  static Tokenizer from_json(const nlohmann::json& j);

 private:
  std::vector<std::string> words_;  // id -> word (specials first)
  std::unordered_map<std::string, int> index_;
};

}  // namespace clasp::models
