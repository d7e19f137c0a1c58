// Request validation: every request is checked here before it reaches the model or the index, so
// bad input (empty or oversize text, NaN/Inf, wrong shapes or widths, k out of range) becomes an
// kInvalidArgument error naming the field, never a crash.
#pragma once

#include <cstdint>

#include "idl/api.h"

namespace clasp::server {

/// Size limits; the defaults keep one request well under the 8 MiB SHM segment.
struct Limits {
  uint32_t max_text_bytes = 1024;        // instruction / query text, UTF-8 bytes
  uint32_t max_k = 1000;
  uint32_t max_steps = 1024;             // T
  uint64_t max_frame_bytes = 1u << 20;   // one encoded frame
  uint64_t max_total_frame_bytes = 64ull << 20;
  uint32_t max_beam = 64;
  uint32_t max_n_best = 16;
  uint32_t max_caption_length = 64;      // tokens
  uint32_t max_label_bytes = 256;
};

/// Throws clasp::Error(kInvalidArgument) naming the first bad field.
void validate_text(const std::string& text, const Limits& limits, const char* what);
/// Checks a trajectory: steps in 1..max_steps, actions T x 2, features T x feature_dim or frames.
void validate_trajectory(const api::Trajectory& t, const Limits& limits, uint32_t feature_dim);
/// Checks an embedding: D means, D sigmas, all finite, sigmas > 0.
void validate_embedding(const api::Embedding& e, uint32_t embed_dim);
void validate(const api::RetrieveRequest& r, const Limits& limits, uint32_t feature_dim, uint32_t embed_dim);
void validate(const api::CaptionRequest& r, const Limits& limits, uint32_t feature_dim);
void validate(const api::IngestRequest& r, const Limits& limits, uint32_t feature_dim);

}  // namespace clasp::server
