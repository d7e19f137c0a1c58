// Row storage shared by every index: two row-major matrices, means (N, padded_dim) and sigmas
// (N, padded_dim), each row zero-padded to a multiple of 16 elements (one AVX-512 register) so
// kernels never need a tail. Elements are stored as fp32, fp16 or int8 with a per-row scale
// (row_codec.h; the graph index uses fp32 only). Separate matrices keep mean-only scans (ip, cosine, csd) reading
// 4*N*padded_dim contiguous bytes; W2 adds the sigma matrix. Per row it also keeps the id,
// modality, metadata and two precomputed constants:
//   bias     = -(||mu||^2 + ||sigma||^2)   CSD and W2 rank as 2<q, x> + bias (see flat_index.cpp)
//   inv_norm = 1 / ||mu||                  cosine
// Rows can live in owned memory or in a memory-mapped snapshot (read-only; copied on first write).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/binary_io.h"
#include "index/aligned_buffer.h"
#include "index/index.h"
#include "index/row_codec.h"

namespace clasp::index {


inline size_t round_up16(size_t d) { return (d + 15) / 16 * 16; }

class VectorStore {
 public:
  explicit VectorStore(size_t dim, Storage storage = Storage::kF32);
  VectorStore(const VectorStore&) = delete;  // mean_/sigma_ point into owned_* or a mapping
  VectorStore& operator=(const VectorStore&) = delete;
  VectorStore(VectorStore&&) = default;      // moving a vector keeps its buffer: pointers stay valid
  VectorStore& operator=(VectorStore&&) = default;

  size_t dim() const { return dim_; }
  size_t padded_dim() const { return dp_; }
  size_t stride() const { return dp_; }  // elements from one row to the next, in both matrices
  Storage storage() const { return storage_; }
  size_t row_bytes() const { return dp_ * code_bytes(storage_); }
  size_t size() const { return ids_.size(); }  // rows, tombstoned ones included
  size_t live() const { return row_of_.size(); }

  /// Mean / sigma of row r (padded_dim floats each); fp32 storage only.
  const float* mean(size_t r) const { return means() + r * dp_; }
  const float* sigma(size_t r) const { return sigmas() + r * dp_; }
  const float* means() const;
  const float* sigmas() const;
  /// Coded rows in any storage (row r starts at r * row_bytes()); int8 per-row scales (nullptr
  /// for fp32 / fp16).
  const uint8_t* mean_codes() const { return mean_; }
  const uint8_t* sigma_codes() const { return sigma_; }
  const float* mean_scales() const { return storage_ == Storage::kI8 ? mean_scale_.data() : nullptr; }
  const float* sigma_scales() const { return storage_ == Storage::kI8 ? sigma_scale_.data() : nullptr; }
  /// Decodes rows [r0, r0 + n) of the mean / sigma matrix into floats padded_dim apart.
  void decode_means(size_t r0, size_t n, float* out) const;
  void decode_sigmas(size_t r0, size_t n, float* out) const;
  uint64_t id(size_t r) const { return ids_[r]; }
  Modality modality(size_t r) const { return static_cast<Modality>(modality_[r]); }
  const uint8_t* modalities() const { return modality_.data(); }
  const float* biases() const { return bias_.data(); }
  const float* inv_norms() const { return inv_norm_.data(); }
  const ItemMeta& meta(size_t r) const { return meta_[r]; }
  const std::vector<uint64_t>& ids() const { return ids_; }

  /// Row of `id`, or nullopt.
  std::optional<size_t> find(uint64_t id) const;
  /// Appends a validated item (the caller checked it); throws on a duplicate id.
  size_t append(const Item& item);
  /// Removes row r by moving the last row into it (the caller's row numbers change).
  void swap_remove(size_t r);
  /// Tombstones row r in place (graph indexes keep row numbers): its id becomes kDeadId and is
  /// forgotten, so the id can be added again as a new row.
  void mark_dead(size_t r);
  bool dead(size_t r) const { return ids_[r] == kDeadId; }
  static constexpr uint64_t kDeadId = ~0ull;  // reserved; refused as an item id
  /// The item stored at row r (fp16 / int8: the decoded values).
  Item item(size_t r) const;
  /// The item stored under `id`, or nullopt: every index's get().
  std::optional<Item> find_item(uint64_t id) const;
  /// Ids of the rows not tombstoned, in row order.
  std::vector<uint64_t> live_ids() const;
  /// How remove() takes a row out: swap_remove (the exact scan) or mark_dead (graph indexes).
  enum class Removal { kSwapLast, kTombstone };
  /// Removes the row holding `id`; false when no row does: every index's remove().
  bool remove(uint64_t id, Removal how);
  void reserve(size_t n);

  /// Serialises dim, storage, rows, constants, ids, modalities and metadata (snapshot v2).
  void save(BinaryWriter& w) const;
  /// Reads what save() wrote (snapshot v1: fp32 rows, no storage field; v2: as written); the
  /// matrices are viewed in place (memory-mapped) when `map_rows`.
  static VectorStore load(BinaryReader& r, bool map_rows);

  /// Bytes held per item (rows + int8 scales + constants + id + modality; metadata excluded).
  size_t bytes_per_item() const {
    return 2 * row_bytes() + (storage_ == Storage::kI8 ? 8 : 0) + 4 + 4 + 8 + 1;
  }

 private:
  void make_owned();  // copy mapped matrices into owned memory before the first write
  void sync_data() { mean_ = owned_mean_.data(), sigma_ = owned_sigma_.data(); }

  size_t dim_, dp_;
  Storage storage_;
  AlignedBytes owned_mean_, owned_sigma_;
  const uint8_t* mean_ = nullptr;
  const uint8_t* sigma_ = nullptr;
  std::shared_ptr<const void> mapping_;  // set while rows are memory-mapped
  std::vector<float> mean_scale_, sigma_scale_;  // int8 only
  std::vector<float> bias_, inv_norm_;
  std::vector<uint64_t> ids_;
  std::vector<uint8_t> modality_;
  std::vector<ItemMeta> meta_;
  std::unordered_map<uint64_t, uint32_t> row_of_;
};

}  // namespace clasp::index
