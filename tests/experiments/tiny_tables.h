// Tiny configurations for the tests of `clasp-eval ablations` and `clasp-eval all`: a CLASP
// model and heads small enough that a whole joint run trains in well under a second.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace clasp::caption::test_support {

inline std::string write_json(const std::filesystem::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(1);
  return p.string();
}

inline nlohmann::json tiny_clasp(const char* variant) {
  return {{"variant", variant},
          {"embed_dim", 8},
          {"text", {{"d_model", 16}, {"layers", 1}, {"heads", 2}, {"ffn", 32}, {"dropout", 0.0}}},
          {"behaviour", {{"d_model", 16}, {"layers", 1}, {"heads", 2}, {"ffn", 32}, {"dropout", 0.0}}},
          {"head", {{"hidden", 16}}},
          {"train", {{"batch_size", 4}, {"warmup_steps", 2}, {"threads", 1}}}};
}

// A tables spec's "aux" section: every head tiny, a few steps each.
inline nlohmann::json tiny_aux() {
  return {{"lm", {{"dim", 16}, {"layers", 1}, {"heads", 2}, {"ffn", 32}, {"max_len", 40}}},
          {"mapper", {{"prefix_len", 3}, {"layers", 1}, {"heads", 2}, {"ffn", 32}}},
          {"prior", {{"hidden", 16}}},
          {"policy", {{"hidden", 16}}},
          {"done", {{"hidden", 16}, {"layers", 2}}},
          {"train", {{"lm_steps", 5}, {"caption_steps", 5}, {"prior_steps", 5}, {"policy_steps", 5},
                     {"done_steps", 5}, {"done_batch", 8}, {"batch_size", 4}}}};
}

}  // namespace clasp::experiments::test_support
