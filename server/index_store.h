// The Store over the real index (index/): a clasp::index::DurableIndex (snapshot + write-ahead
// log, fdatasync'd before add returns) when a directory is given, else an in-memory index from the
// factory string ("Flat", "HNSW32,ef=64", ...). Local ids are the index item ids, assigned here in
// insertion order (max existing id + 1 after a restart).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "index/durable_index.h"
#include "index/index.h"
#include "server/engine.h"

namespace clasp::server {

class IndexStore : public Store {
 public:
  /// `description`: an index/factory.h string; `dir` "" = memory only.
  IndexStore(const std::string& description, uint32_t embed_dim, const std::string& dir);
  std::string version() const override;
  uint64_t size() const override;
  /// index/gaussian.h score names; "cosine" first (the default).
  std::vector<std::string> scores() const override { return {"cosine", "ip", "csd", "w2", "mc"}; }
  uint64_t add(const StoredEntry& entry) override;
  std::optional<StoredEntry> get(uint64_t local_id) const override;
  std::vector<api::Hit> search(const api::Embedding& query, uint32_t k, const std::string& score,
                               const std::string& label_prefix) const override;
  /// Folds the log into a fresh snapshot (shutdown).
  void flush() override;

 private:
  const index::Index& idx() const { return durable_ ? durable_->index() : *memory_; }

  std::string description_;
  std::unique_ptr<index::DurableIndex> durable_;
  std::unique_ptr<index::Index> memory_;
  std::mutex add_mu_;
  uint64_t next_id_ = 0;
};

}  // namespace clasp::server
