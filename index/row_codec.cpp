#include "index/row_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"

#if defined(__AVX512F__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 inside _mm512 intrinsics
#include <immintrin.h>
#endif

namespace clasp::index {

const char* storage_name(Storage s) {
  switch (s) {
    case Storage::kF32: return "fp32";
    case Storage::kF16: return "fp16";
    case Storage::kI8: return "int8";
  }
  return "?";
}

Storage parse_storage(std::string_view name) {
  for (Storage s : {Storage::kF32, Storage::kF16, Storage::kI8})
    if (name == storage_name(s)) return s;
  CLASP_CHECK(false, "unknown storage '", name, "' (known: fp32, fp16, int8)");
  return Storage::kF32;
}

size_t code_bytes(Storage s) { return s == Storage::kF32 ? 4 : s == Storage::kF16 ? 2 : 1; }

void check_encodable(Storage s, std::span<const float> x, const char* field, uint64_t id) {
  if (s != Storage::kF16) return;
  for (size_t k = 0; k < x.size(); ++k)
    CLASP_CHECK(std::fabs(x[k]) <= 65504.0f, "item ", id, ": ", field, "[", k, "] = ", x[k],
                " is outside the fp16 range (|x| <= 65504) of this index's storage");
}

uint16_t half_from_float(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  const uint16_t sign = static_cast<uint16_t>((u >> 16) & 0x8000);
  const uint32_t a = u & 0x7fffffff;
  if (a > 0x7f800000) return sign | 0x7e00;           // NaN (quiet)
  if (a >= 0x477ff000) return sign | 0x7c00;          // >= 65520 rounds to infinity
  if (a < 0x38800000) {                               // below 2^-14: subnormal half (or zero)
    const float scaled = std::fabs(f) * 16777216.0f;  // units of 2^-24, exact
    return sign | static_cast<uint16_t>(std::nearbyint(scaled));  // 1024 = smallest normal: right
  }
  uint32_t v = a - 0x38000000;     // rebias the exponent from 127 to 15
  v += 0x0fff + ((v >> 13) & 1);  // round to nearest even on the 13 dropped bits
  return sign | static_cast<uint16_t>(v >> 13);
}

float float_from_half(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000) << 16, e = (h >> 10) & 0x1f, m = h & 0x3ff;
  uint32_t u;
  if (e == 0) {
    const float v = std::ldexp(static_cast<float>(m), -24);
    return sign ? -v : v;
  }
  if (e == 31) u = sign | 0x7f800000 | (m << 13);
  else u = sign | ((e + 112) << 23) | (m << 13);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

float encode_row(Storage s, const float* x, size_t dp, uint8_t* codes) {
  switch (s) {
    case Storage::kF32: std::memcpy(codes, x, dp * 4); return 1.0f;
    case Storage::kF16: {
      uint16_t* h = reinterpret_cast<uint16_t*>(codes);
#if defined(__AVX512F__)
      for (size_t k = 0; k < dp; k += 16)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(h + k),
                            _mm512_cvtps_ph(_mm512_loadu_ps(x + k), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
#else
      for (size_t k = 0; k < dp; ++k) h[k] = half_from_float(x[k]);
#endif
      return 1.0f;
    }
    case Storage::kI8: {
      float mx = 0;
      for (size_t k = 0; k < dp; ++k) mx = std::max(mx, std::fabs(x[k]));
      int8_t* c = reinterpret_cast<int8_t*>(codes);
      if (mx == 0) {
        std::memset(c, 0, dp);
        return 0.0f;
      }
      const float inv = 127.0f / mx;
      for (size_t k = 0; k < dp; ++k)
        c[k] = static_cast<int8_t>(std::clamp(std::nearbyint(x[k] * inv), -127.0f, 127.0f));
      return mx / 127.0f;
    }
  }
  return 1.0f;
}

void decode_rows(Storage s, const uint8_t* codes, size_t row_bytes, const float* scales, size_t n, size_t dp,
                 float* out, size_t out_stride) {
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* c = codes + i * row_bytes;
    float* o = out + i * out_stride;
    switch (s) {
      case Storage::kF32: std::memcpy(o, c, dp * 4); break;
      case Storage::kF16: {
        const uint16_t* h = reinterpret_cast<const uint16_t*>(c);
#if defined(__AVX512F__)
        for (size_t k = 0; k < dp; k += 16)
          _mm512_storeu_ps(o + k, _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(h + k))));
#else
        for (size_t k = 0; k < dp; ++k) o[k] = float_from_half(h[k]);
#endif
        break;
      }
      case Storage::kI8: {
        const int8_t* q = reinterpret_cast<const int8_t*>(c);
        const float sc = scales[i];
#if defined(__AVX512F__)
        const __m512 vs = _mm512_set1_ps(sc);
        for (size_t k = 0; k < dp; k += 16)
          _mm512_storeu_ps(o + k, _mm512_mul_ps(vs, _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(
                                                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + k))))));
#else
        for (size_t k = 0; k < dp; ++k) o[k] = sc * q[k];
#endif
        break;
      }
    }
  }
}

}  // namespace clasp::index
