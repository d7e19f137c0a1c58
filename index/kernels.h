// Inner-product kernels behind the exact scan. All widths are multiples of 16 floats (rows and
// queries are zero-padded, see vector_store.h); rows are `stride` floats apart. AVX-512 when the
// build targets it, portable loops otherwise.
//   dots_1      one query: memory-bound streaming dot products (the single-query path), with
//               fused decoding for fp16 and int8 rows (dots_1_f16, dots_1_i8; row_codec.h)
//   dots_multi  2..~32 queries: each row is read once from memory and dotted with every query
//               (queries stay in L1), the streaming micro-batch kernel
//   dots_tile32 32 queries packed transposed: a register-blocked 8-row x 32-query outer-product
//               micro-kernel (GEMM-style, broadcast of row elements), the compute-bound path
#pragma once

#include <cstddef>
#include <cstdint>

namespace clasp::index::kernels {

/// out[i] = <q, rows + i*stride> over `width` floats, for i in [0, n).
void dots_1(const float* q, const float* rows, size_t n, size_t stride, size_t width, float* out);

/// dots_1 over fp16 rows (IEEE binary16, decoded on the fly).
void dots_1_f16(const float* q, const uint16_t* rows, size_t n, size_t stride, size_t width, float* out);
/// dots_1 over int8 rows: out[i] = scales[i] * <q, codes of row i> (row_codec.h).
void dots_1_i8(const float* q, const int8_t* rows, const float* scales, size_t n, size_t stride, size_t width,
               float* out);

/// out[i*b + j] = <q + j*q_stride, rows + i*stride>, for i in [0, n), j in [0, b).
void dots_multi(const float* q, size_t b, size_t q_stride, const float* rows, size_t n, size_t stride,
                size_t width, float* out);

/// Packs queries [b][q_stride] (b <= 32) transposed into qt[width][32], zero-filling missing queries.
void pack_tile32(const float* q, size_t b, size_t q_stride, size_t width, float* qt);

/// out[i*32 + j] = <query j of the packed tile, rows + i*stride>, for i in [0, n).
void dots_tile32(const float* qt, const float* rows, size_t n, size_t stride, size_t width, float* out);

/// <a, b> over `width` floats (a multiple of 16): the graph index's distance.
float dot(const float* a, const float* b, size_t width);

/// True when the AVX-512 kernels were compiled in.
bool have_avx512();

}  // namespace clasp::index::kernels
