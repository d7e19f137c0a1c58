#include "server/index_store.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "index/factory.h"

namespace clasp::server {

IndexStore::IndexStore(const std::string& description, uint32_t embed_dim, const std::string& dir)
    : description_(description) {
  CLASP_CHECK(embed_dim > 0, "index width must be > 0");
  if (dir.empty()) {
    memory_ = index::make_index(description, embed_dim);
  } else {
    durable_ = index::DurableIndex::open(dir, description, embed_dim);
    if (durable_->replayed_records() || durable_->dropped_tail_bytes())
      spdlog::info("index {}: replayed {} log records, dropped {} torn tail bytes", dir, durable_->replayed_records(),
                   durable_->dropped_tail_bytes());
  }
  for (uint64_t id : idx().ids()) next_id_ = std::max(next_id_, id + 1);
}

std::string IndexStore::version() const {
  std::string v = idx().description();
  if (durable_) v += "/gen" + std::to_string(durable_->generation());
  return v;
}

uint64_t IndexStore::size() const { return idx().size(); }

uint64_t IndexStore::add(const StoredEntry& entry) {
  index::Item item;
  item.modality = index::Modality::kBehaviour;
  item.mean = entry.embedding.mean;
  item.sigma = entry.embedding.sigma;
  item.meta.label = entry.label;
  item.meta.text = entry.instruction;
  std::lock_guard lock(add_mu_);
  item.id = next_id_;
  if (durable_) durable_->add(item);  // logged and synced before it returns
  else memory_->add(item);
  return next_id_++;
}

std::optional<StoredEntry> IndexStore::get(uint64_t local_id) const {
  auto item = idx().get(local_id);
  if (!item) return std::nullopt;
  return StoredEntry{{item->mean, item->sigma}, item->meta.label, item->meta.text};
}

std::vector<api::Hit> IndexStore::search(const api::Embedding& query, uint32_t k, const std::string& score,
                                         const std::string& label_prefix) const {
  index::SearchParams params;
  params.score = index::parse_score(score);
  params.modality = index::Modality::kBehaviour;
  params.threads = 1;  // the daemon parallelises across requests (worker pool), not inside one
  const index::Index& ix = idx();
  const size_t n = ix.size();
  if (n == 0) return {};
  // A label filter is applied after the search, so fetch everything when one is given.
  const size_t fetch = label_prefix.empty() ? std::min<size_t>(k, n) : n;
  const index::GaussianView q{query.mean, query.sigma};
  std::vector<api::Hit> hits;
  for (const index::Hit& h : ix.search_one(q, fetch, params)) {
    auto item = ix.get(h.id);
    if (!item) continue;  // removed between search and get
    if (!label_prefix.empty() && item->meta.label.compare(0, label_prefix.size(), label_prefix) != 0) continue;
    hits.push_back({h.id, h.score, item->meta.label, item->meta.text});
    if (hits.size() >= k) break;
  }
  return hits;
}

void IndexStore::flush() {
  if (durable_ && durable_->log_records() > 0) durable_->checkpoint();
}

}  // namespace clasp::server
