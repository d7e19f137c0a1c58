#include "index/wal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/binary_io.h"
#include "common/checksum.h"
#include "common/error.h"

namespace clasp::index {

namespace {

constexpr char kMagic[8] = {'C', 'L', 'A', 'S', 'P', 'W', 'A', 'L'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderSize = 32;
constexpr uint32_t kMaxRecord = 64u << 20;  // 64 MiB: far above any item (dim <= 65536)

std::string errno_text() { return std::strerror(errno); }

std::vector<uint8_t> make_header(uint64_t base) {
  std::vector<uint8_t> h(kHeaderSize, 0);
  std::memcpy(h.data(), kMagic, 8);
  std::memcpy(h.data() + 8, &kVersion, 4);
  std::memcpy(h.data() + 16, &base, 8);
  const uint32_t crc = crc32c(h.data(), 24);
  std::memcpy(h.data() + 24, &crc, 4);
  return h;
}

template <typename T>
void put(std::vector<uint8_t>& b, const T& v) {
  const size_t at = b.size();  // resize + memcpy: GCC 12 misreports insert() of small spans
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}
void put_str(std::vector<uint8_t>& b, const std::string& s) {
  put<uint32_t>(b, static_cast<uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

// Bounds-checked reader over one record payload.
struct Cursor {
  const uint8_t* p;
  size_t n, pos = 0;
  bool ok = true;
  template <typename T>
  T get() {
    T v{};
    if (pos + sizeof(T) > n) {
      ok = false;
      return v;
    }
    std::memcpy(&v, p + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string str() {
    const uint32_t len = get<uint32_t>();
    if (!ok || pos + len > n) {
      ok = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p + pos), len);
    pos += len;
    return s;
  }
  void floats(std::vector<float>& v, uint32_t count) {
    if (pos + size_t(count) * 4 > n) {
      ok = false;
      return;
    }
    v.resize(count);
    std::memcpy(v.data(), p + pos, size_t(count) * 4);
    pos += size_t(count) * 4;
  }
};

bool parse_record(const uint8_t* p, size_t n, WriteAheadLog::Record* rec) {
  Cursor c{p, n};
  const uint8_t type = c.get<uint8_t>();
  if (type == 1) {
    rec->type = WriteAheadLog::Record::Type::kAdd;
    rec->item.id = c.get<uint64_t>();
    const uint8_t mod = c.get<uint8_t>();
    if (mod > 1) return false;
    rec->item.modality = static_cast<Modality>(mod);
    const uint32_t dim = c.get<uint32_t>();
    c.floats(rec->item.mean, dim);
    c.floats(rec->item.sigma, dim);
    rec->item.meta.label = c.str();
    rec->item.meta.text = c.str();
    rec->item.meta.episode = c.str();
  } else if (type == 2) {
    rec->type = WriteAheadLog::Record::Type::kRemove;
    rec->item.id = c.get<uint64_t>();
  } else {
    return false;
  }
  return c.ok && c.pos == n;
}

}  // namespace

WriteAheadLog::WriteAheadLog(WriteAheadLog&& o) noexcept { *this = std::move(o); }

WriteAheadLog& WriteAheadLog::operator=(WriteAheadLog&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    base_ = o.base_;
    records_ = o.records_;
    size_ = o.size_;
    dropped_ = o.dropped_;
    o.fd_ = -1;
  }
  return *this;
}

WriteAheadLog::~WriteAheadLog() {
  if (fd_ >= 0) ::close(fd_);
}

WriteAheadLog WriteAheadLog::open(const std::string& path, uint64_t new_base_generation,
                                  std::vector<Record>* replay, uint64_t* base_generation) {
  if (::access(path.c_str(), F_OK) != 0) {
    const auto h = make_header(new_base_generation);
    write_file_atomic(path, h);
  }
  WriteAheadLog log;
  log.path_ = path;
  log.fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (log.fd_ < 0) throw Error(ErrorCode::kIo, path + ": cannot open log: " + errno_text());
  struct stat st {};
  if (::fstat(log.fd_, &st) != 0) throw Error(ErrorCode::kIo, path + ": cannot stat log: " + errno_text());
  std::vector<uint8_t> buf(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (got < buf.size()) {
    const ssize_t r = ::pread(log.fd_, buf.data() + got, buf.size() - got, static_cast<off_t>(got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) throw Error(ErrorCode::kIo, path + ": read failed: " + errno_text());
    got += static_cast<size_t>(r);
  }
  CLASP_CHECK_CODE(buf.size() >= kHeaderSize, ErrorCode::kCorrupt, path, ": truncated log header (",
                   buf.size(), " bytes)");
  CLASP_CHECK_CODE(std::memcmp(buf.data(), kMagic, 8) == 0, ErrorCode::kCorrupt, path,
                   ": not a CLASPWAL log (bad magic)");
  uint32_t crc, version;
  std::memcpy(&crc, buf.data() + 24, 4);
  CLASP_CHECK_CODE(crc32c(buf.data(), 24) == crc, ErrorCode::kCorrupt, path, ": log header checksum mismatch");
  std::memcpy(&version, buf.data() + 8, 4);
  CLASP_CHECK_CODE(version == kVersion, ErrorCode::kUnsupported, path, ": log version ", version,
                   " is not supported (this build reads ", kVersion, ")");
  std::memcpy(&log.base_, buf.data() + 16, 8);

  size_t pos = kHeaderSize;
  std::vector<Record> records;
  while (pos < buf.size()) {
    const size_t left = buf.size() - pos;
    uint32_t len = 0, rcrc = 0;
    bool torn = left < 8;
    if (!torn) {
      std::memcpy(&len, buf.data() + pos, 4);
      std::memcpy(&rcrc, buf.data() + pos + 4, 4);
      torn = len > kMaxRecord || 8 + size_t(len) > left;  // runs past the end of the file
    }
    if (torn) break;
    const uint8_t* payload = buf.data() + pos + 8;
    Record rec;
    const bool good = crc32c(payload, len) == rcrc && parse_record(payload, len, &rec);
    if (!good) {
      // A bad record that ends the file is the torn last write; anything after it means corruption.
      CLASP_CHECK_CODE(pos + 8 + len == buf.size(), ErrorCode::kCorrupt, path, ": corrupt log record at offset ",
                       pos, " followed by ", buf.size() - pos - 8 - len, " more bytes; refusing to replay");
      break;
    }
    records.push_back(std::move(rec));
    pos += 8 + len;
  }
  if (pos < buf.size()) {
    log.dropped_ = buf.size() - pos;
    if (::ftruncate(log.fd_, static_cast<off_t>(pos)) != 0 || ::fsync(log.fd_) != 0)
      throw Error(ErrorCode::kIo, path + ": cannot truncate torn tail: " + errno_text());
  }
  log.size_ = pos;
  log.records_ = records.size();
  if (replay) *replay = std::move(records);
  if (base_generation) *base_generation = log.base_;
  return log;
}

namespace {
// Frames a payload as a record: u32 length, u32 CRC-32C, payload.
void frame(std::vector<uint8_t>& out, const std::vector<uint8_t>& payload, const std::string& path) {
  CLASP_CHECK(payload.size() <= kMaxRecord, path, ": log record too large (", payload.size(), " bytes)");
  put<uint32_t>(out, static_cast<uint32_t>(payload.size()));
  put<uint32_t>(out, crc32c(payload.data(), payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
}

std::vector<uint8_t> add_payload(const Item& item) {
  std::vector<uint8_t> p;
  p.reserve(32 + item.mean.size() * 8 + item.meta.label.size() + item.meta.text.size() + item.meta.episode.size());
  put<uint8_t>(p, 1);
  put<uint64_t>(p, item.id);
  put<uint8_t>(p, static_cast<uint8_t>(item.modality));
  put<uint32_t>(p, static_cast<uint32_t>(item.mean.size()));
  const auto* m = reinterpret_cast<const uint8_t*>(item.mean.data());
  p.insert(p.end(), m, m + item.mean.size() * 4);
  if (item.sigma.empty()) {
    p.insert(p.end(), item.mean.size() * 4, 0);
  } else {
    const auto* s = reinterpret_cast<const uint8_t*>(item.sigma.data());
    p.insert(p.end(), s, s + item.sigma.size() * 4);
  }
  put_str(p, item.meta.label);
  put_str(p, item.meta.text);
  put_str(p, item.meta.episode);
  return p;
}
}  // namespace

void WriteAheadLog::append_records(const std::vector<uint8_t>& rec, size_t count) {
  // pwrite at our own offset: a failed earlier append can never leave a gap we then skip.
  size_t done = 0;
  while (done < rec.size()) {
    const ssize_t w = ::pwrite(fd_, rec.data() + done, rec.size() - done, static_cast<off_t>(size_ + done));
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) throw Error(ErrorCode::kIo, path_ + ": log write failed: " + errno_text());
    done += static_cast<size_t>(w);
  }
  if (::fdatasync(fd_) != 0) throw Error(ErrorCode::kIo, path_ + ": log fdatasync failed: " + errno_text());
  size_ += rec.size();
  records_ += count;
}

void WriteAheadLog::append_payload(const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> rec;
  rec.reserve(8 + payload.size());
  frame(rec, payload, path_);
  append_records(rec, 1);
}

void WriteAheadLog::append_adds(std::span<const Item> items) {
  std::vector<uint8_t> rec;
  for (const Item& it : items) frame(rec, add_payload(it), path_);
  if (!items.empty()) append_records(rec, items.size());
}

void WriteAheadLog::append_add(const Item& item) { append_payload(add_payload(item)); }

void WriteAheadLog::append_remove(uint64_t id) {
  std::vector<uint8_t> p;
  put<uint8_t>(p, 2);
  put<uint64_t>(p, id);
  append_payload(p);
}

void WriteAheadLog::reset(uint64_t base_generation) {
  const auto h = make_header(base_generation);
  write_file_atomic(path_, h);
  const int fd = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw Error(ErrorCode::kIo, path_ + ": cannot reopen log: " + errno_text());
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  base_ = base_generation;
  records_ = 0;
  size_ = kHeaderSize;
  dropped_ = 0;
}

}  // namespace clasp::index
