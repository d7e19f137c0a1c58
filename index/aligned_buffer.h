// Aligned, huge-page-advised buffers for everything the index reads at random over large arrays
// (rows, graph links, visited marks): with 4 KiB pages a random read of a 1 GB matrix also misses
// the TLB; with 2 MiB pages the whole of it is covered by a few hundred entries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clasp::index {

/// Allocates `bytes` 64-byte aligned; buffers of 4 MiB and more are 2 MiB aligned and advised
/// to use transparent huge pages (first touch ~10x faster in this VM, fewer TLB misses in scans).
void* allocate_rows(size_t bytes);
void free_rows(void* p, size_t bytes);

/// 64-byte aligned buffer (std::vector with an aligned, huge-page-advised allocator).
template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(size_t n) { return static_cast<T*>(allocate_rows(n * sizeof(T))); }
  void deallocate(T* p, size_t n) { free_rows(p, n * sizeof(T)); }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
};
using AlignedFloats = std::vector<float, AlignedAllocator<float>>;
using AlignedBytes = std::vector<uint8_t, AlignedAllocator<uint8_t>>;

}  // namespace clasp::index
