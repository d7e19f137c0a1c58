// index/aligned_buffer: small buffers are 64-byte aligned heap blocks, large ones (>= 4 MiB) are
// 2 MiB aligned mappings; both are writable end to end and free cleanly.
#include "index/aligned_buffer.h"

#include <cstdint>
#include <numeric>

#include <gtest/gtest.h>

namespace clasp::index {
namespace {

TEST(AlignedBuffer, SmallAndLargeAllocationsAreAlignedAndWritable) {
  for (size_t bytes : {size_t(1), size_t(64), size_t(1000), size_t(4u << 20) - 1, size_t(4u << 20),
                       size_t(9u << 20) + 3}) {
    auto* p = static_cast<uint8_t*>(allocate_rows(bytes));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % 64, 0u) << bytes;
    if (bytes >= (4u << 20)) EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (2u << 20), 0u) << bytes;
    p[0] = 1;
    p[bytes - 1] = 2;
    EXPECT_EQ(p[0] + p[bytes - 1], bytes == 1 ? 4 : 3);
    free_rows(p, bytes);
  }
  free_rows(nullptr, 123);  // a no-op, like free(nullptr)
}

TEST(AlignedBuffer, VectorsKeepAlignmentAcrossGrowth) {
  AlignedFloats v;
  for (int i = 0; i < 300000; ++i) {  // crosses the 4 MiB threshold while growing
    v.push_back(static_cast<float>(i));
    if ((i & (i + 1)) == 0) ASSERT_EQ(reinterpret_cast<uintptr_t>(v.data()) % 64, 0u) << i;
  }
  EXPECT_EQ(v[123456], 123456.0f);
  AlignedBytes b(100, 7);
  EXPECT_EQ(std::accumulate(b.begin(), b.end(), 0), 700);
  EXPECT_TRUE(AlignedAllocator<float>() == AlignedAllocator<uint8_t>());
}

}  // namespace
}  // namespace clasp::index
