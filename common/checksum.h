// CRC-32C (Castagnoli), the checksum of every clasp file format and log record.
// Uses the SSE4.2 crc32 instruction when the build targets it (~8 GB/s per core), else a table.
#pragma once

#include <cstddef>
#include <cstdint>

namespace clasp {

/// CRC-32C of `size` bytes at `data`, continuing from `crc` (0 for a fresh checksum).
uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);

}  // namespace clasp
