#include "tests/support/engine_doubles.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <queue>

#include <spdlog/spdlog.h>

#include "common/checksum.h"
#include "common/rng.h"

namespace clasp::server::testing {

namespace {

uint64_t fnv1a(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

void normalise(std::vector<float>& v) {
  double n = 0;
  for (float x : v) n += double(x) * x;
  n = std::sqrt(n);
  if (n > 0)
    for (float& x : v) x = static_cast<float>(x / n);
}

}  // namespace

HashingModel::HashingModel(uint32_t feature_dim, uint32_t embed_dim, uint64_t seed)
    : feature_dim_(feature_dim), embed_dim_(embed_dim), seed_(seed) {
  CLASP_CHECK(feature_dim >= 1 && feature_dim <= 65536 && embed_dim >= 1 && embed_dim <= 4096,
              "hashing model widths out of range");
  Rng rng(seed);
  projection_.resize(size_t{feature_dim + 2} * embed_dim);
  for (float& w : projection_) w = static_cast<float>(rng.normal());
}

std::string HashingModel::version() const {
  return "hashing-model/F" + std::to_string(feature_dim_) + "/D" + std::to_string(embed_dim_) + "/seed" +
         std::to_string(seed_);
}

api::Embedding HashingModel::encode_text(std::string_view text) {
  // Bag of lower-cased words, each hashed to a signed unit in one dimension.
  api::Embedding e{std::vector<float>(embed_dim_, 0.f), std::vector<float>(embed_dim_, 0.1f)};
  std::string word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const uint64_t h = fnv1a(word);
    e.mean[h % embed_dim_] += (h >> 63) ? 1.f : -1.f;
    word.clear();
  };
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) word.push_back(static_cast<char>(std::tolower(c)));
    else flush_word();
  }
  flush_word();
  normalise(e.mean);
  return e;
}

api::Embedding HashingModel::encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                              uint32_t steps) {
  CLASP_CHECK(steps > 0 && features.size() == size_t{steps} * feature_dim_ && actions.size() == size_t{steps} * 2,
              "hashing model: shapes do not match T = ", steps);
  // Mean-pool [features, actions] over time (F+2), then project to D.
  std::vector<double> pooled(feature_dim_ + 2, 0.0);
  for (uint32_t t = 0; t < steps; ++t) {
    for (uint32_t f = 0; f < feature_dim_; ++f) pooled[f] += features[size_t{t} * feature_dim_ + f];
    pooled[feature_dim_] += actions[2 * t];
    pooled[feature_dim_ + 1] += actions[2 * t + 1];
  }
  api::Embedding e{std::vector<float>(embed_dim_, 0.f), std::vector<float>(embed_dim_, 0.1f)};
  for (size_t i = 0; i < pooled.size(); ++i) {
    const double p = pooled[i] / steps;
    for (uint32_t d = 0; d < embed_dim_; ++d) e.mean[d] += static_cast<float>(p * projection_[i * embed_dim_ + d]);
  }
  normalise(e.mean);
  return e;
}

// --- ExactLogStore ------------------------------------------------------------------------------
//
// store.log layout: "CLASPLOG" (8 bytes), u32 version = 1, then records:
//   u32 payload_size, u32 crc32c(payload), payload =
//   u32 dim, float mean[dim], float sigma[dim], u32 |label|, label, u32 |instruction|, instruction

namespace {
constexpr char kLogMagic[8] = {'C', 'L', 'A', 'S', 'P', 'L', 'O', 'G'};
constexpr uint32_t kLogVersion = 1;
constexpr uint32_t kMaxRecord = 64u << 20;

void append_u32(std::vector<uint8_t>& b, uint32_t v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  b.insert(b.end(), p, p + 4);
}
void append_bytes(std::vector<uint8_t>& b, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  b.insert(b.end(), p, p + n);
}

void write_all(int fd, const void* data, size_t n, const std::string& path) {
  const auto* p = static_cast<const uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    CLASP_CHECK_CODE(w > 0, ErrorCode::kIo, "write to ", path, " failed: ", std::strerror(errno));
    p += w;
    n -= static_cast<size_t>(w);
  }
}
}  // namespace

ExactLogStore::ExactLogStore(uint32_t embed_dim, const std::string& dir) : embed_dim_(embed_dim) {
  CLASP_CHECK(embed_dim > 0, "store width must be > 0");
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  path_ = (std::filesystem::path(dir) / "store.log").string();
  if (std::filesystem::exists(path_)) replay(path_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  CLASP_CHECK_CODE(fd_ >= 0, ErrorCode::kIo, "cannot open ", path_, ": ", std::strerror(errno));
  if (::lseek(fd_, 0, SEEK_END) == 0) {
    std::vector<uint8_t> head;
    append_bytes(head, kLogMagic, 8);
    append_u32(head, kLogVersion);
    write_all(fd_, head.data(), head.size(), path_);
    ::fsync(fd_);
  }
}

ExactLogStore::~ExactLogStore() {
  if (fd_ >= 0) ::close(fd_);
}

void ExactLogStore::replay(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  CLASP_CHECK_CODE(f, ErrorCode::kIo, "cannot read ", path);
  std::unique_ptr<FILE, int (*)(FILE*)> guard(f, &std::fclose);
  char magic[8];
  uint32_t version = 0;
  const size_t got = std::fread(magic, 1, 8, f);
  if (got == 0) return;  // empty file: a crash before the header was synced
  CLASP_CHECK_CODE(got == 8 && std::memcmp(magic, kLogMagic, 8) == 0, ErrorCode::kCorrupt, path,
                   ": not a clasp store log (bad magic)");
  CLASP_CHECK_CODE(std::fread(&version, 4, 1, f) == 1 && version == kLogVersion, ErrorCode::kUnsupported, path,
                   ": unsupported log version ", version);
  long good_end = std::ftell(f);
  std::vector<uint8_t> payload;
  for (;;) {
    uint32_t size = 0, crc = 0;
    if (std::fread(&size, 4, 1, f) != 1 || std::fread(&crc, 4, 1, f) != 1) break;
    if (size > kMaxRecord) break;
    payload.resize(size);
    if (std::fread(payload.data(), 1, size, f) != size) break;
    if (crc32c(payload.data(), size) != crc) break;
    // Parse; a record that checksums but does not parse is corruption, not a torn tail.
    size_t pos = 0;
    auto take = [&](void* out, size_t n) {
      CLASP_CHECK_CODE(pos + n <= payload.size(), ErrorCode::kCorrupt, path, ": malformed record at offset ",
                       good_end);
      std::memcpy(out, payload.data() + pos, n);
      pos += n;
    };
    uint32_t dim = 0;
    take(&dim, 4);
    CLASP_CHECK_CODE(dim == embed_dim_, ErrorCode::kCorrupt, path, ": record of width ", dim, ", store width ",
                     embed_dim_);
    StoredEntry e;
    e.embedding.mean.resize(dim);
    e.embedding.sigma.resize(dim);
    take(e.embedding.mean.data(), 4ull * dim);
    take(e.embedding.sigma.data(), 4ull * dim);
    for (std::string* s : {&e.label, &e.instruction}) {
      uint32_t n = 0;
      take(&n, 4);
      CLASP_CHECK_CODE(n <= payload.size(), ErrorCode::kCorrupt, path, ": bad string length");
      s->resize(n);
      take(s->data(), n);
    }
    double nn = 0;
    for (float x : e.embedding.mean) nn += double(x) * x;
    norms_.push_back(static_cast<float>(std::sqrt(nn)));
    entries_.push_back(std::move(e));
    good_end = std::ftell(f);
  }
  std::fseek(f, 0, SEEK_END);
  if (std::ftell(f) != good_end) {
    spdlog::warn("{}: dropping a torn or corrupt tail after {} records (offset {})", path, entries_.size(), good_end);
    guard.reset();
    std::filesystem::resize_file(path, static_cast<uintmax_t>(good_end));
  }
}

std::string ExactLogStore::version() const { return "exact-log-store/v" + std::to_string(kLogVersion); }

uint64_t ExactLogStore::size() const {
  std::shared_lock lock(mu_);
  return entries_.size();
}

uint64_t ExactLogStore::add(const StoredEntry& entry) {
  CLASP_CHECK(entry.embedding.mean.size() == embed_dim_ && entry.embedding.sigma.size() == embed_dim_,
              "entry width does not match the store width ", embed_dim_);
  std::vector<uint8_t> rec;
  append_u32(rec, 0);
  append_u32(rec, 0);
  append_u32(rec, embed_dim_);
  append_bytes(rec, entry.embedding.mean.data(), 4ull * embed_dim_);
  append_bytes(rec, entry.embedding.sigma.data(), 4ull * embed_dim_);
  for (const std::string* s : {&entry.label, &entry.instruction}) {
    append_u32(rec, static_cast<uint32_t>(s->size()));
    append_bytes(rec, s->data(), s->size());
  }
  const uint32_t size = static_cast<uint32_t>(rec.size() - 8);
  const uint32_t crc = crc32c(rec.data() + 8, size);
  std::memcpy(rec.data(), &size, 4);
  std::memcpy(rec.data() + 4, &crc, 4);
  double nn = 0;
  for (float x : entry.embedding.mean) nn += double(x) * x;
  std::unique_lock lock(mu_);
  if (fd_ >= 0) {
    write_all(fd_, rec.data(), rec.size(), path_);
    CLASP_CHECK_CODE(::fdatasync(fd_) == 0, ErrorCode::kIo, "fdatasync ", path_, ": ", std::strerror(errno));
  }
  entries_.push_back(entry);
  norms_.push_back(static_cast<float>(std::sqrt(nn)));
  return entries_.size() - 1;
}

std::optional<StoredEntry> ExactLogStore::get(uint64_t local_id) const {
  std::shared_lock lock(mu_);
  if (local_id >= entries_.size()) return std::nullopt;
  return entries_[local_id];
}

std::vector<api::Hit> ExactLogStore::search(const api::Embedding& query, uint32_t k, const std::string& score,
                                       const std::string& label_prefix) const {
  CLASP_CHECK(query.mean.size() == embed_dim_, "query width ", query.mean.size(), " != store width ", embed_dim_);
  enum { kCos, kIp, kW2 } kind;
  if (score == "cosine") kind = kCos;
  else if (score == "ip") kind = kIp;
  else if (score == "w2") kind = kW2;
  else throw Error(ErrorCode::kInvalidArgument, "unknown score '" + score + "'");
  double qn = 0;
  for (float x : query.mean) qn += double(x) * x;
  qn = std::sqrt(qn);
  using Scored = std::pair<float, uint64_t>;  // (score, id)
  // Higher score first, ties by ascending id; as the heap's "less" it keeps the worst on top.
  auto better = [](const Scored& a, const Scored& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  std::priority_queue<Scored, std::vector<Scored>, decltype(better)> heap(better);
  std::shared_lock lock(mu_);
  for (uint64_t i = 0; i < entries_.size(); ++i) {
    const StoredEntry& e = entries_[i];
    if (!label_prefix.empty() && e.label.compare(0, label_prefix.size(), label_prefix) != 0) continue;
    double s = 0;
    if (kind == kW2) {
      for (uint32_t d = 0; d < embed_dim_; ++d) {
        const double dm = double(query.mean[d]) - e.embedding.mean[d];
        const double ds = (query.sigma.empty() ? 0.0 : double(query.sigma[d])) - e.embedding.sigma[d];
        s -= dm * dm + ds * ds;
      }
    } else {
      for (uint32_t d = 0; d < embed_dim_; ++d) s += double(query.mean[d]) * e.embedding.mean[d];
      if (kind == kCos) s = (qn > 0 && norms_[i] > 0) ? s / (qn * norms_[i]) : 0.0;
    }
    const Scored c{static_cast<float>(s), i};
    if (heap.size() < k) heap.push(c);
    else if (better(c, heap.top())) {
      heap.pop();
      heap.push(c);
    }
  }
  std::vector<api::Hit> hits(heap.size());
  for (size_t i = hits.size(); i-- > 0;) {
    const auto [s, id] = heap.top();
    heap.pop();
    hits[i] = {id, s, entries_[id].label, entries_[id].instruction};
  }
  return hits;
}

void ExactLogStore::flush() {
  std::unique_lock lock(mu_);
  if (fd_ >= 0) ::fsync(fd_);
}

StoredEntry random_entry(Rng& rng, uint32_t dim, int i) {
  StoredEntry e;
  for (uint32_t d = 0; d < dim; ++d) {
    e.embedding.mean.push_back(static_cast<float>(rng.normal()));
    e.embedding.sigma.push_back(static_cast<float>(0.1 + rng.uniform()));
  }
  e.label = "label" + std::to_string(i % 3);
  e.instruction = "instruction " + std::to_string(i);
  return e;
}

}  // namespace clasp::server::testing
