#include "index/aligned_buffer.h"

#include <sys/mman.h>

#include <new>

namespace clasp::index {

namespace {
constexpr size_t kHugeMin = 4u << 20, kHuge = 2u << 20;

size_t huge_round(size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }
}  // namespace

void* allocate_rows(size_t bytes) {
  if (bytes < kHugeMin) return ::operator new(bytes, std::align_val_t(64));
  void* p = mmap(nullptr, huge_round(bytes), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  madvise(p, huge_round(bytes), MADV_HUGEPAGE);  // advisory: ignored where THP is off
  return p;
}

void free_rows(void* p, size_t bytes) {
  if (!p) return;
  if (bytes < kHugeMin) return ::operator delete(p, std::align_val_t(64));
  munmap(p, huge_round(bytes));
}

}  // namespace clasp::index
