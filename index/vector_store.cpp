#include "index/vector_store.h"

#include <cmath>
#include <cstring>

#include "common/error.h"

namespace clasp::index {

namespace {
constexpr uint64_t kMaxDim = 1u << 16;
constexpr uint64_t kMaxItems = 1ull << 32;
}  // namespace

VectorStore::VectorStore(size_t dim) : dim_(dim), dp_(round_up16(dim)) {
  CLASP_CHECK(dim > 0 && dim <= kMaxDim, "index dimension must be in 1..", kMaxDim, ", got ", dim);
}

std::optional<size_t> VectorStore::find(uint64_t id) const {
  auto it = row_of_.find(id);
  if (it == row_of_.end()) return std::nullopt;
  return it->second;
}

void VectorStore::make_owned() {
  if (!mapping_) return;
  AlignedFloats m(mean_, mean_ + size() * dp_), sg(sigma_, sigma_ + size() * dp_);
  owned_mean_ = std::move(m);
  owned_sigma_ = std::move(sg);
  mapping_.reset();
  sync_data();
}

void VectorStore::reserve(size_t n) {
  make_owned();
  owned_mean_.reserve(n * dp_);
  owned_sigma_.reserve(n * dp_);
  sync_data();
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
  owned_mean_.resize(owned_mean_.size() + dp_, 0.0f);
  owned_sigma_.resize(owned_sigma_.size() + dp_, 0.0f);
  sync_data();
  float* mrow = owned_mean_.data() + r * dp_;
  float* srow = owned_sigma_.data() + r * dp_;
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
  if (r != last) {
    std::memcpy(owned_mean_.data() + r * dp_, owned_mean_.data() + last * dp_, dp_ * sizeof(float));
    std::memcpy(owned_sigma_.data() + r * dp_, owned_sigma_.data() + last * dp_, dp_ * sizeof(float));
    bias_[r] = bias_[last];
    inv_norm_[r] = inv_norm_[last];
    ids_[r] = ids_[last];
    modality_[r] = modality_[last];
    meta_[r] = std::move(meta_[last]);
    row_of_[ids_[r]] = static_cast<uint32_t>(r);
  }
  owned_mean_.resize(last * dp_);
  owned_sigma_.resize(last * dp_);
  sync_data();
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
  it.mean.assign(mean(r), mean(r) + dim_);
  it.sigma.assign(sigma(r), sigma(r) + dim_);
  it.meta = meta_[r];
  return it;
}

void VectorStore::save(BinaryWriter& w) const {
  w.put<uint64_t>(dim_);
  w.put<uint64_t>(size());
  w.put_array(std::span<const float>(mean_, size() * dp_));
  w.put_array(std::span<const float>(sigma_, size() * dp_));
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
  const uint64_t n = r.get<uint64_t>("item count");
  CLASP_CHECK_CODE(n <= kMaxItems, ErrorCode::kCorrupt, r.path(), ": bad item count ", n);
  VectorStore s(dim);
  const uint64_t floats = n * s.stride();
  auto means = r.view_array<float>("means", floats);
  auto sigmas = r.view_array<float>("sigmas", floats);
  CLASP_CHECK_CODE(means.size() == floats && sigmas.size() == floats, ErrorCode::kCorrupt, r.path(),
                   ": mean/sigma matrices have ", means.size(), "/", sigmas.size(), " floats, expected ", floats);
  if (map_rows) {
    s.mapping_ = r.keep_alive();
    s.mean_ = means.data();
    s.sigma_ = sigmas.data();
  } else {
    s.owned_mean_.assign(means.begin(), means.end());
    s.owned_sigma_.assign(sigmas.begin(), sigmas.end());
    s.sync_data();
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
