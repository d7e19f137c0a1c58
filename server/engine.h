// The two things the service core needs, as small interfaces of its own so that it can be tested
// in-process and knows nothing of how they are built: a Model (text and behaviour encoders, an
// optional frame encoder and captioner) and a Store (the index of behaviour distributions with
// their labels). server/clasp_model_adapter.h and server/index_store.h adapt the real models/ and
// index/ to them (server/engine_factory.h builds them from a config); the tests use doubles of
// their own (tests/support/engine_doubles.h, tests/server/test_engine.h).
//
// Both must be safe to call from several worker threads at once.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "idl/api.h"

namespace clasp::server {

class Model {
 public:
  virtual ~Model() = default;
  /// Human-readable version, e.g. the checkpoint's name and hash.
  virtual std::string version() const = 0;
  /// Width D of every embedding (means and sigmas).
  virtual uint32_t embed_dim() const = 0;
  /// Width F of per-step behaviour features.
  virtual uint32_t feature_dim() const = 0;
  /// Text -> Gaussian embedding (D means, D sigmas).
  virtual api::Embedding encode_text(std::string_view text) = 0;
  /// Features (T x F, row-major) and actions (T x 2) -> Gaussian embedding.
  virtual api::Embedding encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                          uint32_t steps) = 0;
  /// T encoded frames (PNG/JPEG) -> features (T x F). Default: unsupported.
  virtual std::vector<float> encode_frames(const std::vector<std::vector<uint8_t>>& frames) {
    throw Error(ErrorCode::kUnsupported, "this model has no frame encoder: send per-step features");
  }
  virtual bool can_caption() const { return false; }
  /// Beam search from a behaviour embedding: up to n_best captions, best first. The service calls
  /// it with ranges already validated (1 <= n_best <= beam, max_length >= 1: idl/limits.h).
  virtual std::vector<api::Caption> caption(const api::Embedding& z, uint32_t beam, uint32_t n_best,
                                            uint32_t max_length) {
    throw Error(ErrorCode::kUnsupported, "this model has no captioner");
  }
};

/// One stored behaviour.
struct StoredEntry {
  api::Embedding embedding;
  std::string label;
  std::string instruction;
};

/// Local ids are 0, 1, 2, ... in insertion order per store; the service maps them to ids unique
/// across shards (local * num_shards + shard).
class Store {
 public:
  virtual ~Store() = default;
  virtual std::string version() const = 0;
  virtual uint64_t size() const = 0;
  /// Score names accepted by search(); the first is the default.
  virtual std::vector<std::string> scores() const = 0;
  /// Adds durably: when this returns, the entry is in a synced log and survives kill -9.
  virtual uint64_t add(const StoredEntry& entry) = 0;
  virtual std::optional<StoredEntry> get(uint64_t local_id) const = 0;
  /// Top-k by `score` (higher first, ties by ascending id); hits carry local ids.
  virtual std::vector<api::Hit> search(const api::Embedding& query, uint32_t k, const std::string& score,
                                       const std::string& label_prefix) const = 0;
  /// Makes everything added so far durable and compacts if the store wants to (shutdown).
  virtual void flush() {}
};

}  // namespace clasp::server
