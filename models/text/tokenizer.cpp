#include "models/text/tokenizer.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/text.h"

namespace clasp::models {

namespace {
const char* const kSpecialWords[] = {"<pad>", "<unk>", "<bos>", "<eos>"};

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    const size_t j = s.find(' ', i);
    const size_t end = j == std::string_view::npos ? s.size() : j;
    if (end > i) out.push_back(s.substr(i, end - i));
    i = end;
  }
  return out;
}
}  // namespace

Tokenizer::Tokenizer() {
  for (const char* w : kSpecialWords) {
    index_.emplace(w, static_cast<int>(words_.size()));
    words_.emplace_back(w);
  }
}

std::string Tokenizer::normalize(std::string_view text) { return clasp::normalise_text(text); }

Tokenizer Tokenizer::build(std::span<const std::string> texts, int min_count) {
  std::map<std::string, int> counts;
  for (const auto& t : texts) {
    const std::string norm = normalize(t);  // split_words returns views into it
    for (auto w : split_words(norm)) ++counts[std::string(w)];
  }
  std::vector<std::pair<std::string, int>> sorted(counts.begin(), counts.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  Tokenizer tok;
  for (const auto& [w, n] : sorted) {
    if (n < min_count) continue;
    tok.index_.emplace(w, static_cast<int>(tok.words_.size()));
    tok.words_.push_back(w);
  }
  return tok;
}

int Tokenizer::id(std::string_view word) const {
  const auto it = index_.find(std::string(word));
  return it == index_.end() ? kUnk : it->second;
}

const std::string& Tokenizer::word(int id) const {
  CLASP_CHECK(id >= 0 && id < size(), "token id ", id, " outside the vocabulary of ", size());
  return words_[static_cast<size_t>(id)];
}

std::vector<int> Tokenizer::encode(std::string_view text, bool bos, bool eos,
                                   int max_tokens) const {
  const std::string norm = normalize(text);
  const auto words = split_words(norm);
  CLASP_CHECK(!words.empty(), "text '", text.substr(0, 80), "' has no words to encode");
  std::vector<int> ids;
  if (bos) ids.push_back(kBos);
  for (auto w : words) ids.push_back(id(w));
  if (eos) ids.push_back(kEos);
  if (max_tokens > 0 && static_cast<int>(ids.size()) > max_tokens) {
    ids.resize(static_cast<size_t>(max_tokens));
    if (eos) ids.back() = kEos;
  }
  return ids;
}

std::string Tokenizer::decode(std::span<const int> ids) const {
  std::string out;
  for (int i : ids) {
    const std::string& w = word(i);
    if (i == kPad || i == kBos || i == kEos) continue;  // <unk> stays visible
    if (!out.empty()) out.push_back(' ');
    out += w;
  }
  return out;
}

nlohmann::json Tokenizer::to_json() const {
  return nlohmann::json{{"words", std::vector<std::string>(words_.begin() + kNumSpecial,
                                                           words_.end())}};
}

Tokenizer Tokenizer::from_json(const nlohmann::json& j) {
  CLASP_CHECK_CODE(j.is_object() && j.contains("words") && j["words"].is_array(),
                   ErrorCode::kCorrupt, "tokenizer JSON lacks a 'words' array");
  Tokenizer tok;
  for (const auto& w : j["words"]) {
    CLASP_CHECK_CODE(w.is_string(), ErrorCode::kCorrupt, "tokenizer word is not a string");
    const std::string s = w.get<std::string>();
    CLASP_CHECK_CODE(!s.empty() && tok.index_.emplace(s, tok.size()).second, ErrorCode::kCorrupt,
                     "tokenizer word '", s, "' is empty or repeated");
    tok.words_.push_back(s);
  }
  return tok;
}

}  // namespace clasp::models
