#include "index/hnsw_index.h"

#include <omp.h>

#include <algorithm>
#include <mutex>

#include "common/error.h"
#include "index/factory.h"
#include "index/kernels.h"
#include "index/scoring.h"

namespace clasp::index {

namespace {
// Prefetches a stored row of `floats` floats (the graph's Touch, see hnsw_graph.h).
inline void prefetch_row(const float* row, size_t floats) {
  for (size_t k = 0; k < floats; k += 16) __builtin_prefetch(row + k);
}

HnswGraph::Params graph_params(const HnswParams& p) {
  CLASP_CHECK(p.ef_search >= 1, "HNSW: ef must be >= 1");
  return {p.M, p.ef_construction, p.seed};
}
}  // namespace

HnswIndex::HnswIndex(size_t dim, HnswParams params)
    : StoreIndex(VectorStore(dim), VectorStore::Removal::kTombstone), params_(params),
      graph_(graph_params(params)) {}

HnswIndex::HnswIndex(VectorStore store, HnswGraph graph, HnswParams params)
    : StoreIndex(std::move(store), VectorStore::Removal::kTombstone), params_(params),
      graph_(std::move(graph)) {
  norm2_.resize(store_.size());
  for (size_t r = 0; r < store_.size(); ++r)
    norm2_[r] = kernels::dot(store_.mean(r), store_.mean(r), store_.padded_dim());
}

std::string HnswIndex::description() const {
  return "HNSW" + std::to_string(params_.M) + ",ef=" + std::to_string(params_.ef_search) +
         ",efC=" + std::to_string(params_.ef_construction);
}

void HnswIndex::insert_rows(size_t first, size_t count) {
  const size_t dp = store_.padded_dim();
  auto sim = [&](uint32_t a, uint32_t b) {
    // -||mu_a - mu_b||^2 via norms and one dot product
    return 2.0f * kernels::dot(store_.mean(a), store_.mean(b), dp) - norm2_[a] - norm2_[b];
  };
  // The norm is read at random beside the row: at 1M rows (4 MB of norms) an unprefetched read
  // was a quarter of the build's time in the graph search (measured with perf).
  auto touch = [&](uint32_t x) {
    prefetch_row(store_.mean(x), dp);
    __builtin_prefetch(&norm2_[x]);
  };
  graph_.reserve(first + count);
  size_t start = first;
  if (first == 0 && count > 0) {
    graph_.insert(0, sim, touch);  // the entry point, before the parallel part
    start = 1;
  }
  const int64_t end = static_cast<int64_t>(first + count);
#pragma omp parallel for schedule(dynamic, 16) if (count > 256)
  for (int64_t r = static_cast<int64_t>(start); r < end; ++r) graph_.insert(static_cast<uint32_t>(r), sim, touch);
}

void HnswIndex::add(const Item& item) {
  check_item(item, store_.dim());
  std::unique_lock lock(mu_);
  const size_t r = store_.append(item);
  norm2_.push_back(kernels::dot(store_.mean(r), store_.mean(r), store_.padded_dim()));
  insert_rows(r, 1);
}

void HnswIndex::add_batch(std::span<const Item> items) {
  for (const Item& it : items) check_item(it, store_.dim());
  std::unique_lock lock(mu_);
  check_batch_ids(items, [&](uint64_t id) { return store_.find(id).has_value(); });
  const size_t first = store_.size();
  store_.reserve(first + items.size());
  size_t added = 0;
  try {
    for (const Item& it : items) {
      const size_t r = store_.append(it);
      norm2_.push_back(kernels::dot(store_.mean(r), store_.mean(r), store_.padded_dim()));
      ++added;
    }
  } catch (...) {
    insert_rows(first, added);  // keep store and graph consistent before rethrowing
    throw;
  }
  insert_rows(first, added);
}

std::vector<std::vector<Hit>> HnswIndex::search(std::span<const GaussianView> queries, size_t k,
                                                const SearchParams& params) const {
  check_queries(queries, store_.dim(), k, params);
  std::shared_lock lock(mu_);
  const size_t b = queries.size();
  std::vector<std::vector<Hit>> out(b);
  const size_t rows = store_.size();
  if (b == 0 || store_.live() == 0) return out;
  const bool mc = params.score == Score::kMatchProb;
  const size_t k_scan = mc ? std::max<size_t>(k, params.mc_candidates ? params.mc_candidates : k) : k;
  const size_t ef0 = std::max<size_t>(k_scan, params.ef_search > 0 ? params.ef_search : params_.ef_search);
  const int filter = params.modality ? static_cast<int>(*params.modality) : -1;
  const size_t dp = store_.padded_dim();
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (b > 1)
  for (int64_t j = 0; j < static_cast<int64_t>(b); ++j) {
    QueryPlan plan = QueryPlan::make(params.score, dp);
    AlignedFloats q(2 * dp);
    plan.fill(queries[j], dp, q.data(), q.data() + dp);
    auto sim = [&](uint32_t node) {
      float dot = kernels::dot(q.data(), store_.mean(node), dp);
      if (plan.with_sigma) dot += kernels::dot(q.data() + dp, store_.sigma(node), dp);
      return plan.key_of(dot, store_, node);
    };
    const float* constants = plan.row_constants(store_);
    auto touch = [&](uint32_t node) {
      prefetch_row(store_.mean(node), dp);
      if (plan.with_sigma) prefetch_row(store_.sigma(node), dp);
      if (constants) __builtin_prefetch(constants + node);
    };
    std::vector<std::pair<float, uint32_t>> kept;
    // Tombstones and the modality filter can leave fewer than k hits in the beam: widen it.
    for (size_t ef = ef0;; ef = std::min(rows, ef * 2)) {
      const auto cands = graph_.search(sim, ef, touch);
      kept.clear();
      for (const auto& c : cands) {
        if (store_.dead(c.second) || (filter >= 0 && int(store_.modality(c.second)) != filter)) continue;
        kept.push_back(c);
        if (kept.size() == k_scan) break;
      }
      if (kept.size() == k_scan || ef >= rows) break;
    }
    if (mc) {
      std::vector<uint32_t> cand_rows;
      for (const auto& c : kept) cand_rows.push_back(c.second);
      out[j] = rescore_match_prob(store_, queries[j], cand_rows, k, params.mc);
      continue;
    }
    out[j].reserve(kept.size());
    for (const auto& c : kept) out[j].push_back({store_.id(c.second), plan.score_of(c.first)});
  }
  return out;
}

double HnswIndex::bytes_per_item() const {
  std::shared_lock lock(mu_);
  return double(store_.bytes_per_item()) + 4 /* norm2 */ + graph_.bytes_per_node();
}

void HnswIndex::save(BinaryWriter& w) const {
  std::shared_lock lock(mu_);
  store_.save(w);
  graph_.save(w);
}

std::unique_ptr<HnswIndex> HnswIndex::load(BinaryReader& r, const std::string& description, bool map) {
  HnswParams p;
  try {
    p = parse_hnsw_description(description);
  } catch (const Error& e) {
    throw Error(ErrorCode::kCorrupt, r.path() + ": " + e.what());
  }
  VectorStore store = VectorStore::load(r, map);
  CLASP_CHECK_CODE(store.storage() == Storage::kF32, ErrorCode::kCorrupt, r.path(), ": HNSW snapshot with ",
                   storage_name(store.storage()), " rows (the graph index stores fp32)");
  HnswGraph graph = HnswGraph::load(r, store.size());
  CLASP_CHECK_CODE(graph.params().M == p.M && graph.params().ef_construction == p.ef_construction,
                   ErrorCode::kCorrupt, r.path(), ": graph parameters disagree with '", description, "'");
  p.seed = graph.params().seed;
  return std::unique_ptr<HnswIndex>(new HnswIndex(std::move(store), std::move(graph), p));
}

}  // namespace clasp::index
