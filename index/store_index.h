// What every index over one VectorStore shares: the store, the lock that guards it (index.h:
// searches and reads shared, add/remove exclusive) and the operations by id. An index adds its
// own search (and, for the graph, the structure it keeps beside the rows).
#pragma once

#include <shared_mutex>

#include "index/index.h"
#include "index/vector_store.h"

namespace clasp::index {

class StoreIndex : public Index {
 public:
  size_t dim() const override { return store_.dim(); }
  /// Live items (a graph index's tombstoned rows excluded).
  size_t size() const override;
  bool remove(uint64_t id) override;
  std::optional<Item> get(uint64_t id) const override;
  /// Ids of the live items, in row order.
  std::vector<uint64_t> ids() const override;

 protected:
  /// `removal`: how remove() takes a row out (the exact scan moves the last row into it, a graph
  /// keeps its row numbers and tombstones it).
  StoreIndex(VectorStore store, VectorStore::Removal removal)
      : store_(std::move(store)), removal_(removal) {}

  mutable std::shared_mutex mu_;
  VectorStore store_;

 private:
  VectorStore::Removal removal_;
};

}  // namespace clasp::index
