// The one container every clasp file format shares: a fixed header (magic, version, payload size,
// payload CRC-32C, header CRC-32C) followed by the payload. Files are written to a temporary file
// in the same directory, fsync'd and renamed, so a reader sees the old file or the new one, never
// half of one. Readers memory-map the file, verify both checksums before handing out a byte, and
// name the file, the offset and the field on any fault.
//
// Layout (little-endian):
//   char     magic[8]       format name, e.g. "CLASPEPS"
//   uint32   version        format version; readers accept a stated range
//   uint32   flags          reserved, 0
//   uint64   payload_size
//   uint32   payload_crc    CRC-32C of the payload
//   uint32   header_crc     CRC-32C of the 28 bytes above
//   payload
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "common/error.h"

namespace clasp {

inline constexpr size_t kFileHeaderSize = 32;

/// Bytes that bring payload offset `pos` up to a multiple of `align` (the payload itself starts
/// 32-byte aligned in a mapping), so arrays can be viewed in place.
inline size_t padding(size_t pos, size_t align) { return (align - pos % align) % align; }

/// Accumulates a payload in memory, then commits it atomically as a file.
class BinaryWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&value, sizeof(T));
  }
  void put_string(std::string_view s);  // u32 length + bytes
  template <typename T>
  void put_array(std::span<const T> values) {  // u64 count, zero padding to alignof(T), elements
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(values.size());
    buf_.resize(buf_.size() + padding(buf_.size(), alignof(T)), 0);
    append(values.data(), values.size_bytes());
  }
  template <typename T>
  void put_vector(const std::vector<T>& values) { put_array(std::span<const T>(values)); }
  void append(const void* data, size_t size);

  size_t size() const { return buf_.size(); }
  const std::vector<uint8_t>& payload() const { return buf_; }

  /// Writes header + payload to `path` atomically (temp file, fsync, rename, fsync dir).
  void commit(const std::string& path, std::string_view magic, uint32_t version) const;

 private:
  std::vector<uint8_t> buf_;
};

/// A verified, memory-mapped file payload with bounds-checked sequential reads.
class BinaryReader {
 public:
  /// Opens `path` and checks magic, version in [min_version, max_version], sizes and checksums.
  /// Throws clasp::Error (kNotFound, kCorrupt or kUnsupported) naming the file and the fault.
  static BinaryReader open(const std::string& path, std::string_view magic, uint32_t min_version,
                           uint32_t max_version);

  uint32_t version() const { return version_; }
  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  const std::string& path() const { return path_; }

  template <typename T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T), what), sizeof(T));
    return value;
  }
  std::string get_string(const char* what, size_t max_length = 1u << 20);
  /// Reads a u64 count and that many elements; refuses counts above max_count.
  template <typename T>
  std::vector<T> get_vector(const char* what, uint64_t max_count = UINT64_MAX) {
    const uint64_t count = get<uint64_t>(what);
    take(padding(pos_, alignof(T)), what);
    const uint64_t n = checked_count(count, sizeof(T), max_count, what);
    std::vector<T> out(n);
    if (n) std::memcpy(out.data(), take(n * sizeof(T), what), n * sizeof(T));
    return out;
  }
  /// Zero-copy view of a u64-counted array; valid while this reader (or a copy) lives.
  template <typename T>
  std::span<const T> view_array(const char* what, uint64_t max_count = UINT64_MAX) {
    const uint64_t count = get<uint64_t>(what);
    take(padding(pos_, alignof(T)), what);
    const uint64_t n = checked_count(count, sizeof(T), max_count, what);
    const uint8_t* p = take(n * sizeof(T), what);
    CLASP_CHECK_CODE(reinterpret_cast<uintptr_t>(p) % alignof(T) == 0, ErrorCode::kCorrupt, path_,
                     ": misaligned array '", what, "' at offset ", pos_);
    return {reinterpret_cast<const T*>(p), static_cast<size_t>(n)};
  }
  /// Raw bytes; throws kCorrupt if fewer than `size` remain.
  const uint8_t* take(size_t size, const char* what);
  /// Throws kCorrupt unless the whole payload was consumed.
  void expect_end() const;

  /// Keeps the mapping alive for views handed out by view_array.
  std::shared_ptr<const void> keep_alive() const { return mapping_; }

 private:
  uint64_t checked_count(uint64_t n, size_t elem, uint64_t max_count, const char* what) const;

  std::string path_;
  std::shared_ptr<const void> mapping_;
  const uint8_t* data_ = nullptr;  // payload start
  size_t size_ = 0;
  size_t pos_ = 0;
  uint32_t version_ = 0;
};

/// Writes `bytes` to `path` atomically (temp file in the same directory, fsync, rename).
void write_file_atomic(const std::string& path, std::span<const uint8_t> head,
                       std::span<const uint8_t> body = {});

}  // namespace clasp
