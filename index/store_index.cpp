#include "index/store_index.h"

#include <mutex>

namespace clasp::index {

size_t StoreIndex::size() const {
  std::shared_lock lock(mu_);
  return store_.live();
}

bool StoreIndex::remove(uint64_t id) {
  std::unique_lock lock(mu_);
  return store_.remove(id, removal_);
}

std::optional<Item> StoreIndex::get(uint64_t id) const {
  std::shared_lock lock(mu_);
  return store_.find_item(id);
}

std::vector<uint64_t> StoreIndex::ids() const {
  std::shared_lock lock(mu_);
  return store_.live_ids();
}

}  // namespace clasp::index
