// Index snapshots: one file per index through common/binary_io (magic "CLASPIDX", versioned,
// CRC-32C checked, written atomically; version 2, version 1 files (fp32 rows) are still read).
// Payload:
//   string description (the factory string, e.g. "Flat", "Flat,int8" or "HNSW32,ef=64")
//   u64    generation (which write-ahead log continues this snapshot, see durable_index.h)
//   VectorStore (vector_store.cpp: dim, row storage (v2), rows (+ int8 scales), per-item
//                constants, ids, modalities, metadata)
//   then per type: HNSW adds its graph (hnsw_index.cpp).
// Loading memory-maps the file; with `map` the row matrix is used in place (zero copy; copied on
// the first add or remove), so opening a large index costs one checksum pass.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "index/index.h"

namespace clasp::index {

/// Writes `index` to `path` atomically (temp file + fsync + rename). Throws kUnsupported for an
/// index type without a snapshot format, kIo when the OS refuses.
void save_index(const Index& index, const std::string& path, uint64_t generation = 0);

struct LoadOptions {
  bool map = true;  // view the row matrix in the mapped file instead of copying it
};

/// Reads a snapshot; throws kNotFound, kCorrupt (bad magic, checksum, truncation, inconsistent
/// content) or kUnsupported (version), naming the file. Never returns a partly loaded index.
std::unique_ptr<Index> load_index(const std::string& path, const LoadOptions& options = {},
                                  uint64_t* generation = nullptr);

/// Snapshot metadata without building the index: description, generation, dim, item count.
struct SnapshotInfo {
  std::string description;
  uint64_t generation = 0, dim = 0, items = 0, file_bytes = 0;
};
SnapshotInfo inspect_index(const std::string& path);

}  // namespace clasp::index
