// Append-only write-ahead log of adds and removes since the last snapshot (durable_index.h).
//
// File layout (little-endian):
//   header (32 bytes): char magic[8] = "CLASPWAL", u32 version = 1, u32 reserved = 0,
//                      u64 base_generation (the snapshot generation this log continues),
//                      u32 header_crc (CRC-32C of the 24 bytes above), u32 reserved = 0
//   records: u32 payload_length, u32 payload_crc (CRC-32C), payload
//     payload of an add:    u8 1, u64 id, u8 modality, u32 dim, f32 mean[dim], f32 sigma[dim],
//                           then label, text, episode as (u32 length, bytes)
//     payload of a remove:  u8 2, u64 id
// Every append is written with one write() and fdatasync'd before it returns, so a returned
// append survives a crash. On open, a damaged *last* record (short, or failing its checksum with
// nothing after it) is a torn write: it is dropped and the file truncated before it. A damaged
// record followed by more data is corruption and is refused (kCorrupt), never half-replayed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "index/index.h"

namespace clasp::index {

class WriteAheadLog {
 public:
  struct Record {
    enum class Type : uint8_t { kAdd = 1, kRemove = 2 };
    Type type;
    Item item;  // kRemove: only item.id is set
  };

  /// Opens `path`, creating an empty log continuing `new_base_generation` if it does not exist.
  /// Intact records are returned in `replay`; the base generation in `base_generation`.
  static WriteAheadLog open(const std::string& path, uint64_t new_base_generation, std::vector<Record>* replay,
                            uint64_t* base_generation);
  WriteAheadLog(WriteAheadLog&& o) noexcept;
  WriteAheadLog& operator=(WriteAheadLog&& o) noexcept;
  WriteAheadLog(const WriteAheadLog&) = delete;
  ~WriteAheadLog();

  /// Appends an add and syncs it to disk before returning.
  void append_add(const Item& item);
  /// Appends many adds with one write and one sync (bulk ingest).
  void append_adds(std::span<const Item> items);
  /// Appends a remove and syncs it to disk before returning.
  void append_remove(uint64_t id);
  /// Atomically replaces the log with an empty one continuing `base_generation`.
  void reset(uint64_t base_generation);

  uint64_t base_generation() const { return base_; }
  uint64_t records() const { return records_; }
  /// Bytes in the file (header included).
  uint64_t bytes() const { return size_; }
  /// Set when open() dropped a torn tail (bytes removed).
  uint64_t dropped_tail_bytes() const { return dropped_; }

 private:
  WriteAheadLog() = default;
  void append_payload(const std::vector<uint8_t>& payload);
  void append_records(const std::vector<uint8_t>& records, size_t count);  // framed; one pwrite + fdatasync

  std::string path_;
  int fd_ = -1;
  uint64_t base_ = 0, records_ = 0, size_ = 0, dropped_ = 0;
};

}  // namespace clasp::index
