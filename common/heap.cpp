#include "common/heap.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace clasp {

void keep_freed_memory_for_reuse() {
#if defined(__GLIBC__)
  // Fixed thresholds also turn off glibc's dynamic mmap threshold, so behaviour is the same on
  // the first request as on the thousandth.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace clasp
