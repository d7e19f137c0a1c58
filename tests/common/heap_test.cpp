// keep_freed_memory_for_reuse: a freed block of a few megabytes stays in the heap for the next
// request instead of going back to the kernel (glibc only).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "common/heap.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace clasp {
namespace {

#if defined(__GLIBC__)
TEST(Heap, FreedBlocksStayForReuse) {
  keep_freed_memory_for_reuse();
  constexpr size_t kBytes = 4 << 20;  // above glibc's default mmap threshold (128 KiB .. 32 MiB dynamic)
  const size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kBytes);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before) << "the block was mapped on its own, not taken from the heap";
  std::free(block);
  // Freed, it is kept: the heap's free bytes include it, nothing was trimmed back to the kernel.
  EXPECT_GE(mallinfo2().fordblks, kBytes);
}
#else
TEST(Heap, NoOpWithoutGlibc) { EXPECT_NO_THROW(keep_freed_memory_for_reuse()); }
#endif

}  // namespace
}  // namespace clasp
