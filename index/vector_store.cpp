#include "index/vector_store.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"

namespace clasp::index {

namespace {
constexpr uint64_t kMaxDim = 1u << 16;
constexpr uint64_t kMaxItems = 1ull << 32;
// Snapshot v2 writes each matrix with its element type, so a mapped load views it aligned.
void put_codes(BinaryWriter& w, Storage s, const uint8_t* p, size_t bytes) {
  switch (s) {
    case Storage::kF32: w.put_array(std::span(reinterpret_cast<const float*>(p), bytes / 4)); break;
    case Storage::kF16: w.put_array(std::span(reinterpret_cast<const uint16_t*>(p), bytes / 2)); break;
    case Storage::kI8: w.put_array(std::span(reinterpret_cast<const int8_t*>(p), bytes)); break;
  }
}

std::span<const uint8_t> view_codes(BinaryReader& r, Storage s, const char* what, uint64_t elems) {
  auto as_bytes = [](auto span) {
    return std::span(reinterpret_cast<const uint8_t*>(span.data()), span.size_bytes());
  };
  switch (s) {
    case Storage::kF32: return as_bytes(r.view_array<float>(what, elems));
    case Storage::kF16: return as_bytes(r.view_array<uint16_t>(what, elems));
    case Storage::kI8: return as_bytes(r.view_array<int8_t>(what, elems));
  }
  return {};
}
}  // namespace

VectorStore::VectorStore(size_t dim, Storage storage) : dim_(dim), dp_(round_up16(dim)), storage_(storage) {
  CLASP_CHECK(dim > 0 && dim <= kMaxDim, "index dimension must be in 1..", kMaxDim, ", got ", dim);
}

const float* VectorStore::means() const {
  CLASP_ASSERT(storage_ == Storage::kF32);
  return reinterpret_cast<const float*>(mean_);
}

const float* VectorStore::sigmas() const {
  CLASP_ASSERT(storage_ == Storage::kF32);
  return reinterpret_cast<const float*>(sigma_);
}

void VectorStore::decode_means(size_t r0, size_t n, float* out) const {
  decode_rows(storage_, mean_ + r0 * row_bytes(), row_bytes(), mean_scales() ? mean_scales() + r0 : nullptr, n,
              dp_, out, dp_);
}

void VectorStore::decode_sigmas(size_t r0, size_t n, float* out) const {
  decode_rows(storage_, sigma_ + r0 * row_bytes(), row_bytes(), sigma_scales() ? sigma_scales() + r0 : nullptr, n,
              dp_, out, dp_);
}

std::optional<size_t> VectorStore::find(uint64_t id) const {
  auto it = row_of_.find(id);
  if (it == row_of_.end()) return std::nullopt;
  return it->second;
}

void VectorStore::make_owned() {
  if (!mapping_) return;
  AlignedBytes m(mean_, mean_ + size() * row_bytes()), sg(sigma_, sigma_ + size() * row_bytes());
  owned_mean_ = std::move(m);
  owned_sigma_ = std::move(sg);
  mapping_.reset();
  sync_data();
}

void VectorStore::reserve(size_t n) {
  make_owned();
  // Grow geometrically: batches of adds would otherwise copy the whole matrix once per batch.
  if (n > ids_.capacity()) n = std::max(n, ids_.capacity() + ids_.capacity() / 2);
  owned_mean_.reserve(n * row_bytes());
  owned_sigma_.reserve(n * row_bytes());
  sync_data();
  if (storage_ == Storage::kI8) mean_scale_.reserve(n), sigma_scale_.reserve(n);
  bias_.reserve(n);
  inv_norm_.reserve(n);
  ids_.reserve(n);
  modality_.reserve(n);
  meta_.reserve(n);
  row_of_.reserve(n);
}

size_t VectorStore::append(const Item& item) {
  CLASP_CHECK(item.id != kDeadId, "item id ", item.id, " is reserved");
  CLASP_CHECK(!row_of_.count(item.id), "item id ", item.id, " is already in the index");
  CLASP_CHECK(size() < kMaxItems, "index is full (", kMaxItems, " items)");
  make_owned();
  const size_t r = size();
  owned_mean_.resize(owned_mean_.size() + row_bytes());
  owned_sigma_.resize(owned_sigma_.size() + row_bytes());
  sync_data();
  thread_local std::vector<float> mrow, srow;  // the padded float rows, then encoded
  mrow.assign(dp_, 0.0f);
  srow.assign(dp_, 0.0f);
  double mm = 0, ss = 0;
  for (size_t i = 0; i < dim_; ++i) {
    mrow[i] = item.mean[i];
    mm += double(item.mean[i]) * item.mean[i];
  }
  if (!item.sigma.empty())
    for (size_t i = 0; i < dim_; ++i) {
      srow[i] = item.sigma[i];
      ss += double(item.sigma[i]) * item.sigma[i];
    }
  const float ms = encode_row(storage_, mrow.data(), dp_, owned_mean_.data() + r * row_bytes());
  const float sgs = encode_row(storage_, srow.data(), dp_, owned_sigma_.data() + r * row_bytes());
  if (storage_ == Storage::kI8) mean_scale_.push_back(ms), sigma_scale_.push_back(sgs);
  bias_.push_back(static_cast<float>(-(mm + ss)));
  inv_norm_.push_back(mm > 0 ? static_cast<float>(1.0 / std::sqrt(mm)) : 0.0f);
  ids_.push_back(item.id);
  modality_.push_back(static_cast<uint8_t>(item.modality));
  meta_.push_back(item.meta);
  row_of_.emplace(item.id, static_cast<uint32_t>(r));
  return r;
}

void VectorStore::swap_remove(size_t r) {
  CLASP_ASSERT(r < size());
  make_owned();
  const size_t last = size() - 1;
  row_of_.erase(ids_[r]);
  const size_t rb = row_bytes();
  if (r != last) {
    std::memcpy(owned_mean_.data() + r * rb, owned_mean_.data() + last * rb, rb);
    std::memcpy(owned_sigma_.data() + r * rb, owned_sigma_.data() + last * rb, rb);
    if (storage_ == Storage::kI8) mean_scale_[r] = mean_scale_[last], sigma_scale_[r] = sigma_scale_[last];
    bias_[r] = bias_[last];
    inv_norm_[r] = inv_norm_[last];
    ids_[r] = ids_[last];
    modality_[r] = modality_[last];
    meta_[r] = std::move(meta_[last]);
    row_of_[ids_[r]] = static_cast<uint32_t>(r);
  }
  owned_mean_.resize(last * rb);
  owned_sigma_.resize(last * rb);
  sync_data();
  if (storage_ == Storage::kI8) mean_scale_.pop_back(), sigma_scale_.pop_back();
  bias_.pop_back();
  inv_norm_.pop_back();
  ids_.pop_back();
  modality_.pop_back();
  meta_.pop_back();
}

void VectorStore::mark_dead(size_t r) {
  CLASP_ASSERT(r < size() && !dead(r));
  row_of_.erase(ids_[r]);
  ids_[r] = kDeadId;
}

Item VectorStore::item(size_t r) const {
  CLASP_ASSERT(r < size());
  Item it;
  it.id = ids_[r];
  it.modality = modality(r);
  std::vector<float> row(dp_);
  decode_means(r, 1, row.data());
  it.mean.assign(row.begin(), row.begin() + dim_);
  decode_sigmas(r, 1, row.data());
  it.sigma.assign(row.begin(), row.begin() + dim_);
  it.meta = meta_[r];
  return it;
}

std::optional<Item> VectorStore::find_item(uint64_t id) const {
  const auto r = find(id);
  if (!r) return std::nullopt;
  return item(*r);
}

std::vector<uint64_t> VectorStore::live_ids() const {
  std::vector<uint64_t> out;
  out.reserve(live());
  for (size_t r = 0; r < size(); ++r)
    if (!dead(r)) out.push_back(id(r));
  return out;
}

bool VectorStore::remove(uint64_t id, Removal how) {
  const auto r = find(id);
  if (!r) return false;
  if (how == Removal::kSwapLast)
    swap_remove(*r);
  else
    mark_dead(*r);
  return true;
}

void VectorStore::save(BinaryWriter& w) const {
  w.put<uint64_t>(dim_);
  w.put<uint32_t>(static_cast<uint32_t>(storage_));
  w.put<uint64_t>(size());
  put_codes(w, storage_, mean_, size() * row_bytes());
  put_codes(w, storage_, sigma_, size() * row_bytes());
  if (storage_ == Storage::kI8) w.put_vector(mean_scale_), w.put_vector(sigma_scale_);
  w.put_vector(bias_);
  w.put_vector(inv_norm_);
  w.put_vector(ids_);
  w.put_vector(modality_);
  for (const ItemMeta& m : meta_) {
    w.put_string(m.label);
    w.put_string(m.text);
    w.put_string(m.episode);
  }
}

VectorStore VectorStore::load(BinaryReader& r, bool map_rows) {
  const uint64_t dim = r.get<uint64_t>("dim");
  CLASP_CHECK_CODE(dim > 0 && dim <= kMaxDim, ErrorCode::kCorrupt, r.path(), ": bad dimension ", dim);
  Storage storage = Storage::kF32;  // snapshot v1 had fp32 rows only
  if (r.version() >= 2) {
    const uint32_t code = r.get<uint32_t>("storage");
    CLASP_CHECK_CODE(code <= static_cast<uint32_t>(Storage::kI8), ErrorCode::kCorrupt, r.path(),
                     ": unknown row storage code ", code);
    storage = static_cast<Storage>(code);
  }
  const uint64_t n = r.get<uint64_t>("item count");
  CLASP_CHECK_CODE(n <= kMaxItems, ErrorCode::kCorrupt, r.path(), ": bad item count ", n);
  VectorStore s(dim, storage);
  const uint64_t elems = n * s.stride();
  auto means = view_codes(r, storage, "means", elems);
  auto sigmas = view_codes(r, storage, "sigmas", elems);
  const uint64_t bytes = n * s.row_bytes();
  CLASP_CHECK_CODE(means.size() == bytes && sigmas.size() == bytes, ErrorCode::kCorrupt, r.path(),
                   ": mean/sigma matrices have ", means.size(), "/", sigmas.size(), " bytes, expected ", bytes);
  if (map_rows) {
    s.mapping_ = r.keep_alive();
    s.mean_ = means.data();
    s.sigma_ = sigmas.data();
  } else {
    s.owned_mean_.assign(means.begin(), means.end());
    s.owned_sigma_.assign(sigmas.begin(), sigmas.end());
    s.sync_data();
  }
  if (storage == Storage::kI8) {
    s.mean_scale_ = r.get_vector<float>("mean scales", n);
    s.sigma_scale_ = r.get_vector<float>("sigma scales", n);
    CLASP_CHECK_CODE(s.mean_scale_.size() == n && s.sigma_scale_.size() == n, ErrorCode::kCorrupt, r.path(),
                     ": int8 scales disagree with the item count ", n);
  }
  s.bias_ = r.get_vector<float>("bias", n);
  s.inv_norm_ = r.get_vector<float>("inv_norm", n);
  s.ids_ = r.get_vector<uint64_t>("ids", n);
  s.modality_ = r.get_vector<uint8_t>("modalities", n);
  CLASP_CHECK_CODE(s.bias_.size() == n && s.inv_norm_.size() == n && s.ids_.size() == n &&
                       s.modality_.size() == n,
                   ErrorCode::kCorrupt, r.path(), ": per-item arrays disagree with the item count ", n);
  s.meta_.resize(n);
  s.row_of_.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    s.meta_[i].label = r.get_string("label");
    s.meta_[i].text = r.get_string("text");
    s.meta_[i].episode = r.get_string("episode");
    CLASP_CHECK_CODE(s.modality_[i] <= 1, ErrorCode::kCorrupt, r.path(), ": bad modality at item ", i);
    if (s.ids_[i] == kDeadId) continue;  // tombstoned row of a graph index
    CLASP_CHECK_CODE(s.row_of_.emplace(s.ids_[i], static_cast<uint32_t>(i)).second, ErrorCode::kCorrupt,
                     r.path(), ": duplicate id ", s.ids_[i]);
  }
  return s;
}

}  // namespace clasp::index
