// Request validation, the one check of every request field: the service (server/service.h) runs
// it before a request reaches the model or the index, against the table of idl/limits.h, so bad
// input (empty or oversize text, NaN/Inf, wrong shapes or widths, k, beam, n_best or max_length
// out of range) becomes a kInvalidArgument error naming the field, never a crash. The layers
// below assert these ranges as invariants instead of checking them again.
#pragma once

#include <cstdint>

#include "idl/api.h"
#include "idl/limits.h"

namespace clasp::server {

/// The daemon's limits: the table of idl/limits.h, read from the config's "limits" section.
using Limits = api::RequestLimits;

/// Throws kInvalidArgument unless every limit admits at least one value (each maximum >= 1).
void validate_limits(const Limits& limits);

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
