#include "index/kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "index/row_codec.h"

#if defined(__AVX512F__)
// GCC 12 warns inside its own _mm512_reduce_add_ps (an undefined-vector idiom); not our code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#endif

namespace clasp::index::kernels {

#if defined(__AVX512F__)

bool have_avx512() { return true; }

float dot(const float* a, const float* b, size_t width) {
  __m512 s0 = _mm512_setzero_ps(), s1 = s0;
  size_t k = 0;
  for (; k + 32 <= width; k += 32) {
    s0 = _mm512_fmadd_ps(_mm512_loadu_ps(a + k), _mm512_loadu_ps(b + k), s0);
    s1 = _mm512_fmadd_ps(_mm512_loadu_ps(a + k + 16), _mm512_loadu_ps(b + k + 16), s1);
  }
  if (k < width) s0 = _mm512_fmadd_ps(_mm512_loadu_ps(a + k), _mm512_loadu_ps(b + k), s0);
  return _mm512_reduce_add_ps(_mm512_add_ps(s0, s1));
}

namespace {

// Software prefetch distance for the streaming kernels, in bytes ahead of the 4-row group being
// read. Four rows read side by side are four short streams per 4 KiB page, which the hardware
// prefetcher ramps up on too late; prefetching each line explicitly keeps the loads ahead.
constexpr size_t kPrefetchBytes = 4096;

// Prefetches the `bytes` that start kPrefetchBytes after `p`, a cache line at a time.
inline void prefetch_ahead(const void* p, size_t bytes) {
  const char* pf = static_cast<const char*>(p) + kPrefetchBytes;
  for (size_t b = 0; b < bytes; b += 64) _mm_prefetch(pf + b, _MM_HINT_T0);
}

// Row element loaders: 16 stored elements -> 16 floats.
struct LoadF32 {
  using Code = float;
  static __m512 load(const float* p) { return _mm512_loadu_ps(p); }
};
struct LoadF16 {
  using Code = uint16_t;
  static __m512 load(const uint16_t* p) { return _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))); }
};
struct LoadI8 {
  using Code = int8_t;
  static __m512 load(const int8_t* p) {
    return _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
  }
};

template <typename L>
void dots_1_impl(const float* q, const typename L::Code* rows, size_t n, size_t stride, size_t width, float* out) {
  // Four rows at a time, two accumulators each: eight independent FMA chains hide the 4-cycle
  // latency, and the query (<= 8 KiB) stays in L1 while the rows stream from memory.
  using C = typename L::Code;
  const size_t group_bytes = 4 * stride * sizeof(C);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const C* r0 = rows + i * stride;
    const C* r1 = r0 + stride;
    const C* r2 = r1 + stride;
    const C* r3 = r2 + stride;
    prefetch_ahead(r0, group_bytes);
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0, a3 = a0, b0 = a0, b1 = a0, b2 = a0, b3 = a0;
    size_t k = 0;
    for (; k + 32 <= width; k += 32) {
      const __m512 qa = _mm512_loadu_ps(q + k), qb = _mm512_loadu_ps(q + k + 16);
      a0 = _mm512_fmadd_ps(L::load(r0 + k), qa, a0);
      a1 = _mm512_fmadd_ps(L::load(r1 + k), qa, a1);
      a2 = _mm512_fmadd_ps(L::load(r2 + k), qa, a2);
      a3 = _mm512_fmadd_ps(L::load(r3 + k), qa, a3);
      b0 = _mm512_fmadd_ps(L::load(r0 + k + 16), qb, b0);
      b1 = _mm512_fmadd_ps(L::load(r1 + k + 16), qb, b1);
      b2 = _mm512_fmadd_ps(L::load(r2 + k + 16), qb, b2);
      b3 = _mm512_fmadd_ps(L::load(r3 + k + 16), qb, b3);
    }
    for (; k < width; k += 16) {
      const __m512 qa = _mm512_loadu_ps(q + k);
      a0 = _mm512_fmadd_ps(L::load(r0 + k), qa, a0);
      a1 = _mm512_fmadd_ps(L::load(r1 + k), qa, a1);
      a2 = _mm512_fmadd_ps(L::load(r2 + k), qa, a2);
      a3 = _mm512_fmadd_ps(L::load(r3 + k), qa, a3);
    }
    out[i] = _mm512_reduce_add_ps(_mm512_add_ps(a0, b0));
    out[i + 1] = _mm512_reduce_add_ps(_mm512_add_ps(a1, b1));
    out[i + 2] = _mm512_reduce_add_ps(_mm512_add_ps(a2, b2));
    out[i + 3] = _mm512_reduce_add_ps(_mm512_add_ps(a3, b3));
  }
  for (; i < n; ++i) {
    const C* r = rows + i * stride;
    __m512 a = _mm512_setzero_ps();
    for (size_t k = 0; k < width; k += 16) a = _mm512_fmadd_ps(L::load(r + k), _mm512_loadu_ps(q + k), a);
    out[i] = _mm512_reduce_add_ps(a);
  }
}

}  // namespace

void dots_1(const float* q, const float* rows, size_t n, size_t stride, size_t width, float* out) {
  dots_1_impl<LoadF32>(q, rows, n, stride, width, out);
}

void dots_1_f16(const float* q, const uint16_t* rows, size_t n, size_t stride, size_t width, float* out) {
  dots_1_impl<LoadF16>(q, rows, n, stride, width, out);
}

#if defined(__AVX512VNNI__) && defined(__AVX512BW__)
namespace {

// int8 rows against the query rounded to int16 (per-query scale max|q| / 32767, a relative error
// of 1.5e-5: negligible beside the rows' own 1/254). vpdpwssd multiplies 32 int16 pairs and adds
// them into 16 int32 lanes: per 32 elements one load, one sign extension and one instruction,
// instead of two conversions and two FMAs per 16 in the float path. A lane gains at most
// 2 * 127 * 32767 per step, so it cannot overflow for widths up to 8192.
constexpr size_t kMaxVnniWidth = 8192;

void dots_1_i8_vnni(const float* q, const int8_t* rows, const float* scales, size_t n, size_t stride,
                    size_t width, float* out) {
  const size_t w32 = (width + 31) / 32 * 32;
  thread_local std::vector<int16_t> q16;
  q16.assign(w32, 0);
  float mx = 0;
  for (size_t k = 0; k < width; ++k) mx = std::max(mx, std::fabs(q[k]));
  const float inv = mx > 0 ? 32767.0f / mx : 0.0f, qscale = mx / 32767.0f;
  for (size_t k = 0; k < width; ++k) q16[k] = static_cast<int16_t>(std::nearbyint(q[k] * inv));
  const int16_t* qq = q16.data();
  const size_t full = width / 32 * 32;            // whole 32-element steps
  const __mmask32 tail = width > full ? 0xFFFF : 0;  // width is a multiple of 16: 0 or 16 left
  auto row16 = [](const int8_t* p) { return _mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))); };
  auto tail16 = [&](const int8_t* p) { return _mm512_cvtepi8_epi16(_mm256_maskz_loadu_epi8(tail, p)); };
  auto finish = [&](__m512i acc, size_t i) {
    out[i] = _mm512_reduce_add_ps(_mm512_cvtepi32_ps(acc)) * qscale * scales[i];
  };
  size_t i = 0;
  const size_t group_bytes = 4 * stride;
  for (; i + 4 <= n; i += 4) {
    const int8_t* r0 = rows + i * stride;
    const int8_t* r1 = r0 + stride;
    const int8_t* r2 = r1 + stride;
    const int8_t* r3 = r2 + stride;
    prefetch_ahead(r0, group_bytes);
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < full; k += 32) {
      const __m512i qk = _mm512_loadu_si512(qq + k);
      a0 = _mm512_dpwssd_epi32(a0, row16(r0 + k), qk);
      a1 = _mm512_dpwssd_epi32(a1, row16(r1 + k), qk);
      a2 = _mm512_dpwssd_epi32(a2, row16(r2 + k), qk);
      a3 = _mm512_dpwssd_epi32(a3, row16(r3 + k), qk);
    }
    if (tail) {
      const __m512i qk = _mm512_loadu_si512(qq + full);
      a0 = _mm512_dpwssd_epi32(a0, tail16(r0 + full), qk);
      a1 = _mm512_dpwssd_epi32(a1, tail16(r1 + full), qk);
      a2 = _mm512_dpwssd_epi32(a2, tail16(r2 + full), qk);
      a3 = _mm512_dpwssd_epi32(a3, tail16(r3 + full), qk);
    }
    finish(a0, i), finish(a1, i + 1), finish(a2, i + 2), finish(a3, i + 3);
  }
  for (; i < n; ++i) {
    const int8_t* r = rows + i * stride;
    __m512i a = _mm512_setzero_si512();
    for (size_t k = 0; k < full; k += 32) a = _mm512_dpwssd_epi32(a, row16(r + k), _mm512_loadu_si512(qq + k));
    if (tail) a = _mm512_dpwssd_epi32(a, tail16(r + full), _mm512_loadu_si512(qq + full));
    finish(a, i);
  }
}

}  // namespace
#endif

void dots_1_i8(const float* q, const int8_t* rows, const float* scales, size_t n, size_t stride, size_t width,
               float* out) {
#if defined(__AVX512VNNI__) && defined(__AVX512BW__)
  if (width <= kMaxVnniWidth) return dots_1_i8_vnni(q, rows, scales, n, stride, width, out);
#endif
  dots_1_impl<LoadI8>(q, rows, n, stride, width, out);
  for (size_t i = 0; i < n; ++i) out[i] *= scales[i];
}

namespace {

// Sums lanes of 16 accumulators into one vector: result lane j = sum of acc[j]'s lanes. A
// transpose-add tree (15 adds of shuffled pairs) instead of 16 separate horizontal reductions.
inline __m512 reduce16(__m512* acc) {
  // Round 1: pairs (0,1),(2,3)...: interleave 128-bit halves... use a simple but correct scheme:
  // add adjacent-lane pairs through unpack, then shuffle 128-bit lanes.
  __m512 s1[8];
  for (int p = 0; p < 8; ++p) {
    const __m512 lo = _mm512_unpacklo_ps(acc[2 * p], acc[2 * p + 1]);  // a0 b0 a1 b1 | ...
    const __m512 hi = _mm512_unpackhi_ps(acc[2 * p], acc[2 * p + 1]);  // a2 b2 a3 b3 | ...
    s1[p] = _mm512_add_ps(lo, hi);  // per 128-bit lane: a01+a23 pattern: [a0+a2, b0+b2, a1+a3, b1+b3]
  }
  __m512 s2[4];
  for (int p = 0; p < 4; ++p) {
    const __m512 lo = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(s1[2 * p]), _mm512_castps_pd(s1[2 * p + 1])));
    const __m512 hi = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(s1[2 * p]), _mm512_castps_pd(s1[2 * p + 1])));
    s2[p] = _mm512_add_ps(lo, hi);  // per 128-bit lane: [A, B, C, D] partial sums of 4 accumulators
  }
  // Now s2[p] holds, in each of its four 128-bit lanes L, the lane-L partial sums of accumulators
  // 4p..4p+3. Transpose 128-bit lanes across the four vectors and add.
  const __m512 t0 = _mm512_shuffle_f32x4(s2[0], s2[1], 0x44);  // s2[0].L0 L1, s2[1].L0 L1
  const __m512 t1 = _mm512_shuffle_f32x4(s2[0], s2[1], 0xEE);  // s2[0].L2 L3, s2[1].L2 L3
  const __m512 t2 = _mm512_shuffle_f32x4(s2[2], s2[3], 0x44);
  const __m512 t3 = _mm512_shuffle_f32x4(s2[2], s2[3], 0xEE);
  const __m512 u0 = _mm512_add_ps(t0, t1);  // [s0.L0+L2, s0.L1+L3, s1.L0+L2, s1.L1+L3]
  const __m512 u1 = _mm512_add_ps(t2, t3);
  const __m512 v0 = _mm512_shuffle_f32x4(u0, u1, 0x88);  // lanes 0,2 of u0, lanes 0,2 of u1
  const __m512 v1 = _mm512_shuffle_f32x4(u0, u1, 0xDD);  // lanes 1,3
  return _mm512_add_ps(v0, v1);
}

}  // namespace

void dots_multi(const float* q, size_t b, size_t q_stride, const float* rows, size_t n, size_t stride,
                size_t width, float* out) {
  // For each row, groups of up to 16 queries: 16 accumulators, one row load feeds 16 FMAs with
  // queries read from L1; the row itself is read from memory once (later groups hit L1).
  alignas(64) float tmp[16];
  for (size_t i = 0; i < n; ++i) {
    const float* r = rows + i * stride;
    float* o = out + i * b;
    for (size_t j0 = 0; j0 < b; j0 += 16) {
      const size_t g = b - j0 < 16 ? b - j0 : 16;
      __m512 acc[16];
      for (int j = 0; j < 16; ++j) acc[j] = _mm512_setzero_ps();
      const float* qg = q + j0 * q_stride;
      if (g == 16) {
        for (size_t k = 0; k < width; k += 16) {
          const __m512 x = _mm512_loadu_ps(r + k);
#pragma GCC unroll 16
          for (int j = 0; j < 16; ++j) acc[j] = _mm512_fmadd_ps(x, _mm512_loadu_ps(qg + j * q_stride + k), acc[j]);
        }
        _mm512_storeu_ps(o + j0, reduce16(acc));
      } else {
        for (size_t k = 0; k < width; k += 16) {
          const __m512 x = _mm512_loadu_ps(r + k);
          for (size_t j = 0; j < g; ++j) acc[j] = _mm512_fmadd_ps(x, _mm512_loadu_ps(qg + j * q_stride + k), acc[j]);
        }
        _mm512_store_ps(tmp, reduce16(acc));
        std::memcpy(o + j0, tmp, g * sizeof(float));
      }
    }
  }
}

void pack_tile32(const float* q, size_t b, size_t q_stride, size_t width, float* qt) {
  for (size_t k = 0; k < width; ++k)
    for (size_t j = 0; j < 32; ++j) qt[k * 32 + j] = j < b ? q[j * q_stride + k] : 0.0f;
}

namespace {

// 8 rows x 32 queries: 16 named accumulators (explicit, so GCC keeps all of them in zmm
// registers), per k two query loads, eight broadcasts and sixteen FMAs.
#define CLASP_TILE_ROW(i)                                  \
  {                                                        \
    const __m512 x = _mm512_set1_ps(r##i[k]);              \
    c##i##0 = _mm512_fmadd_ps(x, q0, c##i##0);             \
    c##i##1 = _mm512_fmadd_ps(x, q1, c##i##1);             \
  }
#define CLASP_TILE_STORE(i)                                \
  _mm512_storeu_ps(out + i * 32, c##i##0);                 \
  _mm512_storeu_ps(out + i * 32 + 16, c##i##1);

inline void tile8(const float* qt, const float* rows, size_t stride, size_t width, float* out) {
  __m512 c00 = _mm512_setzero_ps(), c01 = c00, c10 = c00, c11 = c00, c20 = c00, c21 = c00, c30 = c00, c31 = c00,
         c40 = c00, c41 = c00, c50 = c00, c51 = c00, c60 = c00, c61 = c00, c70 = c00, c71 = c00;
  const float *r0 = rows, *r1 = r0 + stride, *r2 = r1 + stride, *r3 = r2 + stride, *r4 = r3 + stride,
              *r5 = r4 + stride, *r6 = r5 + stride, *r7 = r6 + stride;
  for (size_t k = 0; k < width; ++k) {
    const __m512 q0 = _mm512_loadu_ps(qt + k * 32), q1 = _mm512_loadu_ps(qt + k * 32 + 16);
    CLASP_TILE_ROW(0) CLASP_TILE_ROW(1) CLASP_TILE_ROW(2) CLASP_TILE_ROW(3)
    CLASP_TILE_ROW(4) CLASP_TILE_ROW(5) CLASP_TILE_ROW(6) CLASP_TILE_ROW(7)
  }
  CLASP_TILE_STORE(0) CLASP_TILE_STORE(1) CLASP_TILE_STORE(2) CLASP_TILE_STORE(3)
  CLASP_TILE_STORE(4) CLASP_TILE_STORE(5) CLASP_TILE_STORE(6) CLASP_TILE_STORE(7)
}
#undef CLASP_TILE_ROW
#undef CLASP_TILE_STORE

inline void tile1(const float* qt, const float* row, size_t width, float* out) {
  __m512 c0 = _mm512_setzero_ps(), c1 = c0;
  for (size_t k = 0; k < width; ++k) {
    const __m512 x = _mm512_set1_ps(row[k]);
    c0 = _mm512_fmadd_ps(x, _mm512_loadu_ps(qt + k * 32), c0);
    c1 = _mm512_fmadd_ps(x, _mm512_loadu_ps(qt + k * 32 + 16), c1);
  }
  _mm512_storeu_ps(out, c0);
  _mm512_storeu_ps(out + 16, c1);
}

}  // namespace

void dots_tile32(const float* qt, const float* rows, size_t n, size_t stride, size_t width, float* out) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) tile8(qt, rows + i * stride, stride, width, out + i * 32);
  for (; i < n; ++i) tile1(qt, rows + i * stride, width, out + i * 32);
}

#else  // portable fallback

bool have_avx512() { return false; }

float dot(const float* a, const float* b, size_t width) {
  float s = 0;
  for (size_t k = 0; k < width; ++k) s += a[k] * b[k];
  return s;
}

void dots_1(const float* q, const float* rows, size_t n, size_t stride, size_t width, float* out) {
  for (size_t i = 0; i < n; ++i) {
    const float* r = rows + i * stride;
    float s = 0;
    for (size_t k = 0; k < width; ++k) s += q[k] * r[k];
    out[i] = s;
  }
}

void dots_1_f16(const float* q, const uint16_t* rows, size_t n, size_t stride, size_t width, float* out) {
  for (size_t i = 0; i < n; ++i) {
    const uint16_t* r = rows + i * stride;
    float s = 0;
    for (size_t k = 0; k < width; ++k) s += q[k] * float_from_half(r[k]);
    out[i] = s;
  }
}

void dots_1_i8(const float* q, const int8_t* rows, const float* scales, size_t n, size_t stride, size_t width,
               float* out) {
  for (size_t i = 0; i < n; ++i) {
    const int8_t* r = rows + i * stride;
    float s = 0;
    for (size_t k = 0; k < width; ++k) s += q[k] * r[k];
    out[i] = s * scales[i];
  }
}

void dots_multi(const float* q, size_t b, size_t q_stride, const float* rows, size_t n, size_t stride,
                size_t width, float* out) {
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < b; ++j) dots_1(q + j * q_stride, rows + i * stride, 1, stride, width, out + i * b + j);
}

void pack_tile32(const float* q, size_t b, size_t q_stride, size_t width, float* qt) {
  for (size_t k = 0; k < width; ++k)
    for (size_t j = 0; j < 32; ++j) qt[k * 32 + j] = j < b ? q[j * q_stride + k] : 0.0f;
}

void dots_tile32(const float* qt, const float* rows, size_t n, size_t stride, size_t width, float* out) {
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < 32; ++j) {
      float s = 0;
      for (size_t k = 0; k < width; ++k) s += qt[k * 32 + j] * rows[i * stride + k];
      out[i * 32 + j] = s;
    }
}

#endif

}  // namespace clasp::index::kernels
