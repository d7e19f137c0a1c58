// The exact index and the oracle for every other one: a blocked scan over all rows with the
// partial top-k fused into each block, split over OpenMP threads. Kernels by batch size b:
//   b = 1       streaming dot products (memory-bound; the floor is 4*N*width bytes per query)
//   b < 32      streaming multi-query kernel: each row is read once for all queries
//   b >= 32     8x32-style register-blocked micro-kernel on transposed query tiles (compute-bound)
// Every score is an inner product plus per-item constants (scoring.h), so distributional scores
// cost the same scan. Rows may be stored as fp32, fp16 or int8 (row_codec.h; factory "Flat",
// "Flat,fp16", "Flat,int8"): single queries stream the coded rows through fused decoding kernels
// (2x / 4x fewer bytes than fp32), batches decode each L2-resident block once for all queries. Locking: store_index.h.
#pragma once

#include <shared_mutex>

#include "index/store_index.h"

namespace clasp::index {

class FlatIndex final : public StoreIndex {
 public:
  explicit FlatIndex(size_t dim, Storage storage = Storage::kF32);
  /// Wraps a loaded store (index_io); the store may be memory-mapped.
  explicit FlatIndex(VectorStore store);

  void validate(const Item& item) const override;
  /// "Flat" (fp32 rows), "Flat,fp16" or "Flat,int8".
  std::string description() const override;
  void add(const Item& item) override;
  void add_batch(std::span<const Item> items) override;
  std::vector<std::vector<Hit>> search(std::span<const GaussianView> queries, size_t k,
                                       const SearchParams& params = {}) const override;

  /// Exact top-k restricted to rows (used by diffusion and tests); caller holds no lock.
  const VectorStore& store() const { return store_; }
  /// Holds the shared lock for callers that read store() directly (index_io).
  std::shared_lock<std::shared_mutex> read_lock() const { return std::shared_lock(mu_); }

 private:
  std::vector<std::vector<Hit>> search_locked(std::span<const GaussianView> queries, size_t k,
                                              const SearchParams& params) const;
};

}  // namespace clasp::index
