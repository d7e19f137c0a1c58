#include "index/durable_index.h"

#include <filesystem>

#include "common/error.h"
#include "index/factory.h"

namespace clasp::index {

std::unique_ptr<DurableIndex> DurableIndex::open(const std::string& dir, const std::string& description,
                                                 size_t dim, const LoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  CLASP_CHECK_CODE(!ec, ErrorCode::kIo, dir, ": cannot create directory: ", ec.message());
  std::unique_ptr<DurableIndex> d(new DurableIndex);
  d->snap_ = (fs::path(dir) / "index.snap").string();
  d->wal_path_ = (fs::path(dir) / "index.wal").string();
  if (fs::exists(d->snap_)) {
    d->index_ = load_index(d->snap_, options, &d->generation_);
    CLASP_CHECK(d->index_->dim() == dim, d->snap_, ": snapshot has dimension ", d->index_->dim(), ", expected ", dim);
    const auto want = make_index(description, dim)->description();
    CLASP_CHECK(d->index_->description() == want, d->snap_, ": snapshot is '", d->index_->description(),
                "', expected '", want, "'");
  } else {
    d->index_ = make_index(description, dim);
  }
  std::vector<WriteAheadLog::Record> records;
  uint64_t base = 0;
  d->wal_ = std::make_unique<WriteAheadLog>(WriteAheadLog::open(d->wal_path_, d->generation_, &records, &base));
  d->dropped_ = d->wal_->dropped_tail_bytes();
  CLASP_CHECK_CODE(base <= d->generation_, ErrorCode::kCorrupt, d->wal_path_, ": log continues generation ", base,
                   " but the snapshot is generation ", d->generation_, " (snapshot missing or replaced?)");
  if (base < d->generation_) {
    d->wal_->reset(d->generation_);  // crash after a checkpoint's snapshot: already folded in
    return d;
  }
  for (size_t i = 0; i < records.size(); ++i) {
    auto& rec = records[i];
    try {
      if (rec.type == WriteAheadLog::Record::Type::kAdd) {
        d->index_->add(rec.item);
      } else {
        CLASP_CHECK(d->index_->remove(rec.item.id), "remove of absent id ", rec.item.id);
      }
    } catch (const Error& e) {
      throw Error(ErrorCode::kCorrupt, d->wal_path_ + ": record " + std::to_string(i) +
                                           " does not apply to the snapshot: " + e.what());
    }
  }
  d->replayed_ = records.size();
  return d;
}

void DurableIndex::add(const Item& item) {
  std::lock_guard lock(write_mu_);
  index_->validate(item);
  CLASP_CHECK(item.id != ~0ull, "item id ", item.id, " is reserved");
  CLASP_CHECK(!index_->get(item.id), "item id ", item.id, " is already in the index");
  wal_->append_add(item);
  index_->add(item);
}

void DurableIndex::add_batch(std::span<const Item> items) {
  std::lock_guard lock(write_mu_);
  for (const Item& it : items) index_->validate(it);
  check_batch_ids(items, [&](uint64_t id) { return index_->get(id).has_value(); });
  wal_->append_adds(items);
  index_->add_batch(items);
}

bool DurableIndex::remove(uint64_t id) {
  std::lock_guard lock(write_mu_);
  if (!index_->get(id)) return false;
  wal_->append_remove(id);
  return index_->remove(id);
}

void DurableIndex::checkpoint() {
  std::lock_guard lock(write_mu_);
  save_index(*index_, snap_, generation_ + 1);
  ++generation_;
  wal_->reset(generation_);
}

uint64_t DurableIndex::log_records() const {
  std::lock_guard lock(write_mu_);
  return wal_->records();
}

}  // namespace clasp::index
