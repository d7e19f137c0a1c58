// Test doubles of the service's two engines (server/engine.h), for the server, e2e and benchmark
// code that needs a Model or a Store without the trained model or the real index. They are NOT
// CLASP: HashingModel hashes words into a fixed random embedding and pools behaviour features
// through a fixed random projection; ExactLogStore is an exact in-memory store with a log of its
// own. The shipped daemon never serves them (server/engine_factory.h).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <vector>

#include "common/rng.h"
#include "server/engine.h"

namespace clasp::server::testing {

/// Deterministic, seed-fixed encoders of the right shapes; no captioner, no frame encoder.
class HashingModel : public Model {
 public:
  HashingModel(uint32_t feature_dim, uint32_t embed_dim, uint64_t seed = 7);
  std::string version() const override;
  uint32_t embed_dim() const override { return embed_dim_; }
  uint32_t feature_dim() const override { return feature_dim_; }
  api::Embedding encode_text(std::string_view text) override;
  api::Embedding encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                  uint32_t steps) override;

 private:
  uint32_t feature_dim_, embed_dim_;
  uint64_t seed_;
  std::vector<float> projection_;  // (feature_dim + 2) x embed_dim, row-major
};

/// Exact in-memory store with an append-only, checksummed, fsync'd log: every add() is durable
/// before it returns; opening replays the log and drops a torn last record (kill -9 mid-append).
/// Scores: "cosine" (of the means, the default), "ip", "w2" (negated 2-Wasserstein squared).
class ExactLogStore : public Store {
 public:
  /// `dir` empty = memory only (nothing durable; tests). Otherwise `dir`/store.log is created or replayed.
  ExactLogStore(uint32_t embed_dim, const std::string& dir);
  ~ExactLogStore() override;
  std::string version() const override;
  uint64_t size() const override;
  std::vector<std::string> scores() const override { return {"cosine", "ip", "w2"}; }
  uint64_t add(const StoredEntry& entry) override;
  std::optional<StoredEntry> get(uint64_t local_id) const override;
  std::vector<api::Hit> search(const api::Embedding& query, uint32_t k, const std::string& score,
                               const std::string& label_prefix) const override;
  void flush() override;

 private:
  void replay(const std::string& path);

  uint32_t embed_dim_;
  mutable std::shared_mutex mu_;
  std::vector<StoredEntry> entries_;
  std::vector<float> norms_;  // |mean| per entry, for cosine
  int fd_ = -1;
  std::string path_;
};

/// Entry `i` of a test collection: random means (unit normal) and sigmas (0.1..1.1) of width `dim`,
/// label "label<i % 3>", instruction "instruction <i>".
StoredEntry random_entry(Rng& rng, uint32_t dim, int i);

}  // namespace clasp::server::testing
