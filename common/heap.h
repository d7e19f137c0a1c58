// Process-wide allocator settings for long-running serving and evaluation loops.
//
// Every caption (and every batched encode) allocates and frees the same few megabytes of Eigen
// temporaries. glibc's defaults give large blocks back to the kernel as soon as they are freed
// (heap trimming above 128 KiB, mmap for blocks above a dynamic threshold), so the next request
// page-faults the same memory in again: at beam 64 a quarter of a caption's CPU time went to page
// faults (measured with perf, docs/captioning.md). Keeping freed memory for reuse removes that.
#pragma once

namespace clasp {

/// Keeps freed heap memory for reuse: blocks up to 32 MiB come from the heap, and the heap is
/// trimmed only when more than 256 MiB at its top are free. Larger blocks (an index's rows) are
/// still mapped and unmapped directly. Call once at the start of main, before threads start; a
/// no-op where the C library is not glibc.
void keep_freed_memory_for_reuse();

}  // namespace clasp
