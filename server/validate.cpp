#include "server/validate.h"

#include <cctype>
#include <cmath>
#include <string>

#include "common/error.h"

namespace clasp::server {

namespace {

// Index of the first non-finite value, or -1.
long first_non_finite(const std::vector<float>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return static_cast<long>(i);
  return -1;
}

bool valid_utf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    for (size_t j = 1; j < n; ++j)
      if ((static_cast<unsigned char>(s[i + j]) >> 6) != 0x2) return false;
    i += n;
  }
  return true;
}

// "NAME = V is outside 1..MAX", the one wording of every count's range.
void check_count(const char* name, uint64_t value, uint64_t max, const char* bound = "") {
  CLASP_CHECK(value >= 1 && value <= max, name, " = ", value, " is outside 1..", max, bound);
}

}  // namespace

void validate_limits(const Limits& limits) {
  api::for_each_limit(limits, [](const char* name, uint64_t max) {
    CLASP_CHECK(max >= 1, "limits.", name, " = ", max, " admits no value; it must be >= 1");
  });
}

void validate_text(const std::string& text, const Limits& limits, const char* what) {
  CLASP_CHECK(!text.empty(), what, " is empty");
  CLASP_CHECK(text.size() <= limits.max_text_bytes, what, " has ", text.size(), " bytes; the limit is ",
              limits.max_text_bytes);
  CLASP_CHECK(text.find('\0') == std::string::npos, what, " contains a NUL byte");
  CLASP_CHECK(valid_utf8(text), what, " is not valid UTF-8");
  bool blank = true;
  for (char c : text) blank = blank && std::isspace(static_cast<unsigned char>(c));
  CLASP_CHECK(!blank, what, " is only whitespace");
}

void validate_trajectory(const api::Trajectory& t, const Limits& limits, uint32_t feature_dim) {
  CLASP_CHECK(t.steps >= 1, "behaviour has no steps");
  CLASP_CHECK(t.steps <= limits.max_steps, "behaviour has ", t.steps, " steps; the limit is ", limits.max_steps);
  CLASP_CHECK(t.actions.size() == uint64_t{t.steps} * 2, "behaviour actions have ", t.actions.size(),
              " values; expected steps x 2 = ", uint64_t{t.steps} * 2);
  const long bad_action = first_non_finite(t.actions);
  CLASP_CHECK(bad_action < 0, "behaviour action value ", bad_action, " is not finite");
  const bool has_features = !t.features.empty() || t.feature_dim != 0;
  const bool has_frames = !t.frames.empty();
  CLASP_CHECK(has_features != has_frames, "behaviour must carry either per-step features or frames, not ",
              has_features ? "both" : "neither");
  if (has_features) {
    CLASP_CHECK(t.feature_dim == feature_dim, "behaviour feature width is ", t.feature_dim, "; the model expects ",
                feature_dim);
    CLASP_CHECK(t.features.size() == uint64_t{t.steps} * feature_dim, "behaviour features have ",
                t.features.size(), " values; expected steps x feature_dim = ", uint64_t{t.steps} * feature_dim);
    const long bad = first_non_finite(t.features);
    CLASP_CHECK(bad < 0, "behaviour feature value ", bad, " is not finite");
  } else {
    CLASP_CHECK(t.frames.size() == t.steps, "behaviour has ", t.frames.size(), " frames for ", t.steps, " steps");
    uint64_t total = 0;
    for (size_t i = 0; i < t.frames.size(); ++i) {
      CLASP_CHECK(!t.frames[i].empty(), "frame ", i, " is empty");
      CLASP_CHECK(t.frames[i].size() <= limits.max_frame_bytes, "frame ", i, " has ", t.frames[i].size(),
                  " bytes; the limit is ", limits.max_frame_bytes);
      total += t.frames[i].size();
    }
    CLASP_CHECK(total <= limits.max_total_frame_bytes, "frames total ", total, " bytes; the limit is ",
                limits.max_total_frame_bytes);
  }
}

void validate_embedding(const api::Embedding& e, uint32_t embed_dim) {
  CLASP_CHECK(e.mean.size() == embed_dim, "embedding mean has ", e.mean.size(), " values; expected ", embed_dim);
  CLASP_CHECK(e.sigma.size() == embed_dim, "embedding sigma has ", e.sigma.size(), " values; expected ", embed_dim);
  const long bm = first_non_finite(e.mean);
  CLASP_CHECK(bm < 0, "embedding mean value ", bm, " is not finite");
  for (size_t i = 0; i < e.sigma.size(); ++i)
    CLASP_CHECK(std::isfinite(e.sigma[i]) && e.sigma[i] > 0, "embedding sigma value ", i, " = ", e.sigma[i],
                " is not a positive finite number");
}

void validate(const api::RetrieveRequest& r, const Limits& limits, uint32_t feature_dim, uint32_t embed_dim) {
  check_count("k", r.k, limits.max_k);
  CLASP_CHECK(r.label_prefix.size() <= limits.max_label_bytes, "label_prefix has ", r.label_prefix.size(),
              " bytes; the limit is ", limits.max_label_bytes);
  switch (r.kind) {
    case api::QueryKind::kText: validate_text(r.text, limits, "query text"); break;
    case api::QueryKind::kBehaviour: validate_trajectory(r.behaviour, limits, feature_dim); break;
    case api::QueryKind::kEmbedding: validate_embedding(r.embedding, embed_dim); break;
    default: CLASP_CHECK(false, "unknown query kind ", static_cast<int>(r.kind));
  }
}

void validate(const api::CaptionRequest& r, const Limits& limits, uint32_t feature_dim) {
  check_count("beam", r.beam, limits.max_beam);
  // n_best is bounded by the beam (a beam holds that many hypotheses) and by the limit.
  if (r.n_best > r.beam) check_count("n_best", r.n_best, r.beam, " (the beam)");
  check_count("n_best", r.n_best, limits.max_n_best, " (max_n_best)");
  check_count("max_length", r.max_length, limits.max_caption_length);
  if (r.behaviour.steps == 0 && r.behaviour.features.empty() && r.behaviour.frames.empty()) return;  // by id
  validate_trajectory(r.behaviour, limits, feature_dim);
}

void validate(const api::IngestRequest& r, const Limits& limits, uint32_t feature_dim) {
  validate_trajectory(r.behaviour, limits, feature_dim);
  if (!r.instruction.empty()) validate_text(r.instruction, limits, "instruction");
  CLASP_CHECK(r.label.size() <= limits.max_label_bytes, "label has ", r.label.size(), " bytes; the limit is ",
              limits.max_label_bytes);
}

}  // namespace clasp::server
