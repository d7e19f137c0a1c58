// Approximate index: an HNSW graph (hnsw_graph.h) over the rows of a VectorStore. The graph is
// built on the squared Euclidean distance between means; a query walks it with its own Score
// (scoring.h keys), so every score is served from the one graph and recall is measured per score
// against FlatIndex. Removal tombstones the row (it still routes searches, never appears in
// results); filtered searches widen ef until k matching items are found or the graph is exhausted.
// Factory strings: "HNSW32" (M = 32), "HNSW16,ef=128,efC=200". Locking: store_index.h.
#pragma once

#include <memory>
#include <shared_mutex>

#include "index/hnsw_graph.h"
#include "index/store_index.h"

namespace clasp::index {

struct HnswParams {
  int M = 32;                 // links per node (2M on level 0); memory is ~8M bytes per item
  int ef_construction = 200;  // build beam; higher = better graph, slower build
  int ef_search = 64;         // default search beam (SearchParams::ef_search overrides); >= k is used
  uint64_t seed = 42;
};

class HnswIndex final : public StoreIndex {
 public:
  HnswIndex(size_t dim, HnswParams params);

  std::string description() const override;
  void add(const Item& item) override;
  /// Builds in parallel (OpenMP threads insert concurrently under per-node locks).
  void add_batch(std::span<const Item> items) override;
  std::vector<std::vector<Hit>> search(std::span<const GaussianView> queries, size_t k,
                                       const SearchParams& params = {}) const override;

  const HnswParams& params() const { return params_; }
  /// Bytes per item: row storage plus graph links.
  double bytes_per_item() const;

  /// Snapshot payload after the description and generation (index_io.h).
  void save(BinaryWriter& w) const;
  static std::unique_ptr<HnswIndex> load(BinaryReader& r, const std::string& description, bool map);

 private:
  HnswIndex(VectorStore store, HnswGraph graph, HnswParams params);
  void insert_rows(size_t first, size_t count);
  HnswParams params_;
  HnswGraph graph_;
  AlignedFloats norm2_;  // |mu|^2 per row, for the build distance (read at random)
};

}  // namespace clasp::index
