// The abstract distribution index: items are diagonal Gaussians (mean + sigma, float32) with an id,
// a modality and metadata; queries are Gaussians too and rank items by a per-query Score.
//
// Thread safety (every implementation): any number of concurrent search()/get()/size() calls may
// run alongside one writer; add()/remove() take an exclusive lock (std::shared_mutex inside the
// index), so a search sees the index either before or after a whole add/remove, never half of it.
// Searches parallelise internally with OpenMP (SearchParams::threads).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "index/gaussian.h"

namespace clasp::index {

enum class Modality : uint8_t { kText = 0, kBehaviour = 1 };

/// "text" / "behaviour"; parse throws kInvalidArgument on anything else.
const char* modality_name(Modality m);
Modality parse_modality(std::string_view name);

/// Free-form item metadata. `label` is the semantic key used by semantic R@k / mAP.
struct ItemMeta {
  std::string label;    // semantic label, e.g. the behaviour family ("push red block left")
  std::string text;     // instruction text for text items
  std::string episode;  // episode reference for behaviour items, e.g. "train/000123"
  bool operator==(const ItemMeta&) const = default;
};

/// One stored item (owning).
struct Item {
  uint64_t id = 0;
  Modality modality = Modality::kBehaviour;
  std::vector<float> mean;   // (dim)
  std::vector<float> sigma;  // (dim), >= 0; empty is stored as zeros
  ItemMeta meta;
  GaussianView view() const { return {mean, sigma}; }
};

/// Per-query knobs. Indexes ignore knobs that do not apply to them.
struct SearchParams {
  Score score = Score::kInnerProduct;
  std::optional<Modality> modality;  // only return items of this modality
  int threads = 0;                   // OpenMP threads for this call; 0 = OpenMP default
  int ef_search = 0;                 // HNSW candidate list size; 0 = the index's default
  // kMatchProb: candidates are first ranked by kExpectedSqDist, the best `mc_candidates` are
  // re-scored by Monte Carlo (0 = score every item, which costs J^2 * dim FLOP per item).
  int mc_candidates = 256;
  MatchProbParams mc;
};

/// One result: item id and its score (higher is better; distances are negated).
struct Hit {
  uint64_t id;
  float score;
  bool operator==(const Hit&) const = default;
};

class Index {
 public:
  virtual ~Index() = default;

  /// Embedding dimension, fixed at construction.
  virtual size_t dim() const = 0;
  /// Number of live items.
  virtual size_t size() const = 0;
  /// The factory string that rebuilds an empty index of this kind, e.g. "HNSW32,ef=64".
  virtual std::string description() const = 0;

  /// Throws kInvalidArgument if `item` cannot be stored here: wrong dimension, NaN/Inf, negative
  /// sigma, or values the row storage cannot represent (fp16: |x| > 65504). add() and add_batch()
  /// call it; DurableIndex calls it before logging, so a logged add always replays.
  virtual void validate(const Item& item) const;
  /// Adds one item; throws kInvalidArgument on wrong dimension, NaN/Inf, negative sigma or an id
  /// that is already present.
  virtual void add(const Item& item) = 0;
  /// Adds many items (implementations may build in parallel); all-or-nothing validation first.
  virtual void add_batch(std::span<const Item> items);
  /// Removes the item; returns false if the id is not present.
  virtual bool remove(uint64_t id);
  /// The stored item, or nullopt.
  virtual std::optional<Item> get(uint64_t id) const = 0;
  /// Ids of all live items, in storage order.
  virtual std::vector<uint64_t> ids() const = 0;

  /// Top-k per query, best first; fewer than k hits when fewer items match the filter.
  /// queries: each of dimension dim(); an empty sigma is a point query (sigma = 0).
  virtual std::vector<std::vector<Hit>> search(std::span<const GaussianView> queries, size_t k,
                                               const SearchParams& params = {}) const = 0;
  /// Convenience: one query.
  std::vector<Hit> search_one(const GaussianView& query, size_t k, const SearchParams& params = {}) const;
};

/// Validates an item against dim (throws kInvalidArgument with the id in the message).
void check_item(const Item& item, size_t dim);
/// Throws kInvalidArgument if an id repeats within `items`, is reserved, or `present(id)`.
void check_batch_ids(std::span<const Item> items, const std::function<bool(uint64_t)>& present);
/// Validates queries (an empty sigma means a point query, sigma = 0) and k.
void check_queries(std::span<const GaussianView> queries, size_t dim, size_t k, const SearchParams& p);

}  // namespace clasp::index
