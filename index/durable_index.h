// A persistent index: a snapshot file (index_io.h) plus a write-ahead log (wal.h) of every add
// and remove since that snapshot. An add or remove is logged and fdatasync'd *before* it is
// applied and before the call returns, so anything acknowledged survives a crash; open() loads
// the snapshot and replays the log. checkpoint() writes a new snapshot (generation g+1,
// atomically) and then starts an empty log continuing g+1; a crash between the two leaves a log
// with base g < g+1, which open() recognises as already folded into the snapshot and discards.
//
// Files in `dir`: index.snap (snapshot), index.wal (log).
// Locking: writers (add/remove/checkpoint) serialise on an internal mutex; searches go straight to
// the index (its own shared_mutex) and run concurrently with them.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "index/index.h"
#include "index/index_io.h"
#include "index/wal.h"

namespace clasp::index {

class DurableIndex {
 public:
  /// Opens dir (created if missing). With no snapshot yet, starts an empty index from
  /// `description` (factory.h) and `dim`; otherwise both must match the snapshot (kInvalidArgument).
  /// Corrupt snapshots or logs are refused (kCorrupt); a torn last log record is dropped.
  static std::unique_ptr<DurableIndex> open(const std::string& dir, const std::string& description, size_t dim,
                                            const LoadOptions& options = {});

  /// Validates, logs (durably), then applies. Throws like Index::add; nothing is logged on error.
  void add(const Item& item);
  /// Validates all, logs all with one sync, then applies (bulk ingest; all-or-nothing validation).
  void add_batch(std::span<const Item> items);
  /// Logs and applies a remove; returns false (and logs nothing) if the id is absent.
  bool remove(uint64_t id);
  /// Writes a snapshot of the current state and empties the log.
  void checkpoint();

  /// The live index, for searches (thread-safe, see index.h). Do not add/remove through it
  /// directly: those changes would not be logged.
  const Index& index() const { return *index_; }
  uint64_t generation() const { return generation_; }
  uint64_t log_records() const;
  uint64_t replayed_records() const { return replayed_; }
  uint64_t dropped_tail_bytes() const { return dropped_; }
  const std::string& snapshot_path() const { return snap_; }
  const std::string& log_path() const { return wal_path_; }

 private:
  DurableIndex() = default;
  std::string snap_, wal_path_;
  std::unique_ptr<Index> index_;
  std::unique_ptr<WriteAheadLog> wal_;
  uint64_t generation_ = 0, replayed_ = 0, dropped_ = 0;
  mutable std::mutex write_mu_;
};

}  // namespace clasp::index
