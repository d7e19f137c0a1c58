#include "index/index.h"

#include <string>
#include <unordered_set>

#include "common/error.h"

namespace clasp::index {

const char* modality_name(Modality m) { return m == Modality::kText ? "text" : "behaviour"; }

Modality parse_modality(std::string_view name) {
  if (name == "text") return Modality::kText;
  if (name == "behaviour" || name == "behavior") return Modality::kBehaviour;
  CLASP_CHECK(false, "unknown modality '", name, "' (expected text or behaviour)");
  return Modality::kText;
}

void Index::add_batch(std::span<const Item> items) {
  for (const Item& it : items) validate(it);
  check_batch_ids(items, [&](uint64_t id) { return get(id).has_value(); });
  for (const Item& it : items) add(it);
}

bool Index::remove(uint64_t id) {
  CLASP_CHECK_CODE(false, ErrorCode::kUnsupported, description(), ": remove is not supported");
  return false;
}

std::vector<Hit> Index::search_one(const GaussianView& query, size_t k, const SearchParams& params) const {
  auto r = search(std::span<const GaussianView>(&query, 1), k, params);
  return std::move(r.front());
}

void Index::validate(const Item& item) const { check_item(item, dim()); }

void check_item(const Item& item, size_t dim) {
  const std::string what = "item " + std::to_string(item.id);
  check_gaussian(item.view(), dim, /*allow_no_sigma=*/true, what.c_str());
  CLASP_CHECK(item.modality == Modality::kText || item.modality == Modality::kBehaviour, what,
              ": bad modality ", int(item.modality));
}

void check_batch_ids(std::span<const Item> items, const std::function<bool(uint64_t)>& present) {
  std::unordered_set<uint64_t> seen;
  seen.reserve(items.size());
  for (const Item& it : items) {
    CLASP_CHECK(it.id != ~0ull, "item id ", it.id, " is reserved");
    CLASP_CHECK(seen.insert(it.id).second, "add_batch: item id ", it.id, " appears twice in the batch");
    CLASP_CHECK(!present(it.id), "add_batch: item id ", it.id, " is already in the index");
  }
}

void check_queries(std::span<const GaussianView> queries, size_t dim, size_t k, const SearchParams& p) {
  CLASP_CHECK(k > 0, "search: k must be > 0");
  CLASP_CHECK(k <= (1u << 20), "search: k = ", k, " is too large");
  CLASP_CHECK(p.threads >= 0 && p.ef_search >= 0 && p.mc_candidates >= 0, "search: negative parameter");
  CLASP_CHECK(p.mc.samples >= 1 && p.mc.samples <= 64, "search: mc.samples must be in 1..64");
  for (size_t i = 0; i < queries.size(); ++i) {
    const std::string what = "query " + std::to_string(i);
    check_gaussian(queries[i], dim, /*allow_no_sigma=*/true, what.c_str());  // empty = point query
  }
}

}  // namespace clasp::index
