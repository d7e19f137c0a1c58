#include "common/binary_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>

#include "common/checksum.h"

namespace clasp {
namespace {

std::string errno_text() { return std::strerror(errno); }

void write_all(int fd, const uint8_t* p, size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error(ErrorCode::kIo, path + ": write failed: " + errno_text());
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
}

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t flags;
  uint64_t payload_size;
  uint32_t payload_crc;
  uint32_t header_crc;
};
static_assert(sizeof(Header) == kFileHeaderSize);

}  // namespace

void BinaryWriter::append(const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  buf_.insert(buf_.end(), p, p + size);
}

void BinaryWriter::put_string(std::string_view s) {
  CLASP_CHECK(s.size() <= UINT32_MAX, "string too long to serialise: ", s.size());
  put<uint32_t>(static_cast<uint32_t>(s.size()));
  append(s.data(), s.size());
}

void BinaryWriter::commit(const std::string& path, std::string_view magic, uint32_t version) const {
  CLASP_ASSERT(magic.size() == 8, "magic must be 8 bytes");
  Header h{};
  std::memcpy(h.magic, magic.data(), 8);
  h.version = version;
  h.payload_size = buf_.size();
  h.payload_crc = crc32c(buf_.data(), buf_.size());
  h.header_crc = crc32c(&h, offsetof(Header, header_crc));
  write_file_atomic(path, {reinterpret_cast<const uint8_t*>(&h), sizeof h}, buf_);
}

void write_file_atomic(const std::string& path, std::span<const uint8_t> head,
                       std::span<const uint8_t> body) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string tmp = (dir / ("." + target.filename().string() + ".tmp." +
                                  std::to_string(::getpid())))
                              .string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(ErrorCode::kIo, path + ": cannot create temporary file: " + errno_text());
  try {
    write_all(fd, head.data(), head.size(), path);
    write_all(fd, body.data(), body.size(), path);
    if (::fsync(fd) != 0) throw Error(ErrorCode::kIo, path + ": fsync failed: " + errno_text());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": rename failed: " + why);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // make the rename itself durable
    ::close(dfd);
  }
}

BinaryReader BinaryReader::open(const std::string& path, std::string_view magic,
                                uint32_t min_version, uint32_t max_version) {
  CLASP_ASSERT(magic.size() == 8, "magic must be 8 bytes");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw Error(errno == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                path + ": cannot open: " + errno_text());
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw Error(ErrorCode::kIo, path + ": cannot stat: " + errno_text());
  }
  const size_t file_size = static_cast<size_t>(st.st_size);
  if (file_size < kFileHeaderSize) {
    ::close(fd);
    throw Error(ErrorCode::kCorrupt, path + ": truncated: " + std::to_string(file_size) +
                                         " bytes is shorter than the " +
                                         std::to_string(kFileHeaderSize) + "-byte header");
  }
  void* map = ::mmap(nullptr, file_size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) throw Error(ErrorCode::kIo, path + ": mmap failed: " + errno_text());
  std::shared_ptr<const void> mapping(map, [file_size](const void* p) {
    ::munmap(const_cast<void*>(p), file_size);
  });

  Header h;
  std::memcpy(&h, map, sizeof h);
  if (std::memcmp(h.magic, magic.data(), 8) != 0) {
    throw Error(ErrorCode::kCorrupt, path + ": not a " + std::string(magic) +
                                         " file (bad magic)");
  }
  if (crc32c(&h, offsetof(Header, header_crc)) != h.header_crc) {
    throw Error(ErrorCode::kCorrupt, path + ": header checksum mismatch");
  }
  if (h.version < min_version || h.version > max_version) {
    throw Error(ErrorCode::kUnsupported,
                path + ": version " + std::to_string(h.version) + " is not supported (this build reads " +
                    std::to_string(min_version) + ".." + std::to_string(max_version) + ")");
  }
  if (h.payload_size != file_size - kFileHeaderSize) {
    throw Error(ErrorCode::kCorrupt, path + ": truncated or padded: header says " +
                                         std::to_string(h.payload_size) + " payload bytes, file has " +
                                         std::to_string(file_size - kFileHeaderSize));
  }
  const auto* payload = static_cast<const uint8_t*>(map) + kFileHeaderSize;
  if (crc32c(payload, h.payload_size) != h.payload_crc) {
    throw Error(ErrorCode::kCorrupt, path + ": payload checksum mismatch (corrupt file)");
  }
  BinaryReader r;
  r.path_ = path;
  r.mapping_ = std::move(mapping);
  r.data_ = payload;
  r.size_ = h.payload_size;
  r.version_ = h.version;
  return r;
}

const uint8_t* BinaryReader::take(size_t size, const char* what) {
  if (size > size_ - pos_) {
    throw Error(ErrorCode::kCorrupt, path_ + ": truncated payload at offset " + std::to_string(pos_) +
                                         " reading '" + what + "' (" + std::to_string(size) +
                                         " bytes wanted, " + std::to_string(size_ - pos_) + " left)");
  }
  const uint8_t* p = data_ + pos_;
  pos_ += size;
  return p;
}

std::string BinaryReader::get_string(const char* what, size_t max_length) {
  const uint32_t n = get<uint32_t>(what);
  if (n > max_length) {
    throw Error(ErrorCode::kCorrupt, path_ + ": string '" + what + "' of length " +
                                         std::to_string(n) + " exceeds the limit " +
                                         std::to_string(max_length));
  }
  const uint8_t* p = take(n, what);
  return std::string(reinterpret_cast<const char*>(p), n);
}

uint64_t BinaryReader::checked_count(uint64_t n, size_t elem, uint64_t max_count,
                                     const char* what) const {
  if (n > max_count || (elem != 0 && n > (size_ - pos_) / elem)) {
    throw Error(ErrorCode::kCorrupt, path_ + ": array '" + what + "' claims " + std::to_string(n) +
                                         " elements, more than the file holds or allows");
  }
  return n;
}

void BinaryReader::expect_end() const {
  if (pos_ != size_) {
    throw Error(ErrorCode::kCorrupt, path_ + ": " + std::to_string(size_ - pos_) +
                                         " unexpected trailing payload bytes");
  }
}

}  // namespace clasp
