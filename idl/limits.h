// The one table of request limits and defaults, shared by the daemon and its clients: the values a
// request carries when its caller sets none (idl/api.h's request structs, the `clasp` CLI), and
// the ranges the daemon accepts. server/validate.cpp checks every request against this table once,
// at the service boundary; the layers below take the ranges as given. The maxima are the daemon's
// config "limits" section (deploy/clasp.json); every count's minimum is 1.
#pragma once

#include <cstdint>

namespace clasp::api {

/// What a request carries unless its caller says otherwise.
struct RequestDefaults {
  uint32_t k = 10;          // retrieval: top-k
  uint32_t beam = 5;        // caption: beam width
  uint32_t n_best = 3;      // caption: captions returned, <= beam
  uint32_t max_length = 24; // caption: tokens
};
inline constexpr RequestDefaults kRequestDefaults{};

/// Upper bounds of the request fields; the defaults keep one request well under the 8 MiB SHM
/// segment.
struct RequestLimits {
  uint32_t max_text_bytes = 1024;                 // instruction / query text, UTF-8 bytes
  uint32_t max_label_bytes = 256;                 // ingest label, retrieval label_prefix
  uint32_t max_k = 1000;                          // k in 1..max_k
  uint32_t max_steps = 1024;                      // T in 1..max_steps
  uint64_t max_frame_bytes = 1u << 20;            // one encoded frame
  uint64_t max_total_frame_bytes = 64ull << 20;   // all frames of a behaviour
  uint32_t max_beam = 64;                         // beam in 1..max_beam
  uint32_t max_n_best = 16;                       // n_best in 1..min(beam, max_n_best)
  uint32_t max_caption_length = 64;               // max_length in 1..max_caption_length
};

/// Calls fn(name, field) for every limit: the one list of their names, which the config's "limits"
/// section reads and writes (server/config.cpp) and the daemon checks (server/validate.cpp).
template <typename Limits, typename Fn>
void for_each_limit(Limits& l, Fn&& fn) {
  fn("max_text_bytes", l.max_text_bytes);
  fn("max_k", l.max_k);
  fn("max_steps", l.max_steps);
  fn("max_frame_bytes", l.max_frame_bytes);
  fn("max_total_frame_bytes", l.max_total_frame_bytes);
  fn("max_beam", l.max_beam);
  fn("max_n_best", l.max_n_best);
  fn("max_caption_length", l.max_caption_length);
  fn("max_label_bytes", l.max_label_bytes);
}

}  // namespace clasp::api
