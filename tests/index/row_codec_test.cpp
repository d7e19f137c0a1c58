#include "index/row_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "common/error.h"
#include "common/rng.h"
#include "index/kernels.h"

namespace clasp::index {
namespace {

std::vector<float> random_row(size_t dp, uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  std::vector<float> x(dp);
  for (auto& v : x) v = static_cast<float>(scale * rng.normal());
  return x;
}

TEST(RowCodec, HalfConversionRoundsToNearestEvenAndKeepsSpecials) {
  EXPECT_EQ(half_from_float(0.0f), 0x0000);
  EXPECT_EQ(half_from_float(-0.0f), 0x8000);
  EXPECT_EQ(half_from_float(1.0f), 0x3c00);
  EXPECT_EQ(half_from_float(-2.0f), 0xc000);
  EXPECT_EQ(half_from_float(65504.0f), 0x7bff);  // largest finite half
  EXPECT_EQ(half_from_float(65520.0f), 0x7c00);  // rounds up to infinity
  EXPECT_EQ(half_from_float(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(half_from_float(std::ldexp(1.0f, -24)), 0x0001);  // smallest subnormal
  EXPECT_EQ(half_from_float(std::ldexp(1.0f, -14)), 0x0400);  // smallest normal
  // Ties: 1 + 2^-11 lies halfway between 1 and 1 + 2^-10 -> even (1); 1 + 3*2^-11 -> 1 + 2^-9.
  EXPECT_EQ(half_from_float(1.0f + std::ldexp(1.0f, -11)), 0x3c00);
  EXPECT_EQ(half_from_float(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02);
  EXPECT_TRUE(std::isnan(float_from_half(half_from_float(std::numeric_limits<float>::quiet_NaN()))));
  for (uint32_t h = 0; h < 0x10000; ++h) {  // every non-NaN half survives float and back
    if ((h & 0x7c00) == 0x7c00 && (h & 0x3ff)) continue;
    EXPECT_EQ(half_from_float(float_from_half(static_cast<uint16_t>(h))), h) << h;
  }
}

TEST(RowCodec, VectorAndScalarHalfPathsAgree) {
  // encode_row/decode_rows use the AVX-512 conversions when built for them; the scalar functions
  // are the reference (normals, subnormals, ties, overflow).
  std::vector<float> x = random_row(64, 3, 100.0);
  x[0] = std::ldexp(1.0f, -20), x[1] = -std::ldexp(3.0f, -25), x[2] = 70000.0f, x[3] = 1.0f + std::ldexp(1.0f, -11);
  std::vector<uint8_t> codes(64 * 2);
  encode_row(Storage::kF16, x.data(), 64, codes.data());
  std::vector<float> back(64);
  decode_rows(Storage::kF16, codes.data(), 128, nullptr, 1, 64, back.data(), 64);
  for (size_t k = 0; k < 64; ++k) {
    uint16_t h;
    std::memcpy(&h, codes.data() + 2 * k, 2);
    EXPECT_EQ(h, half_from_float(x[k])) << k << " " << x[k];
    EXPECT_EQ(back[k], float_from_half(h)) << k;
  }
}

TEST(RowCodec, RoundTripErrorWithinTheCodecBound) {
  const size_t dp = 80;
  for (Storage s : {Storage::kF32, Storage::kF16, Storage::kI8}) {
    const auto x = random_row(dp, 9, 0.1);
    std::vector<uint8_t> codes(dp * code_bytes(s));
    const float scale = encode_row(s, x.data(), dp, codes.data());
    std::vector<float> back(dp);
    decode_rows(s, codes.data(), codes.size(), &scale, 1, dp, back.data(), dp);
    float mx = 0;
    for (float v : x) mx = std::max(mx, std::fabs(v));
    for (size_t k = 0; k < dp; ++k) {
      const double bound = s == Storage::kF32 ? 0.0 : s == Storage::kF16 ? std::fabs(x[k]) * 0x1p-11 : mx / 254.0 * 1.0001;
      EXPECT_LE(std::fabs(back[k] - x[k]), bound) << storage_name(s) << " element " << k;
    }
  }
  std::vector<float> zero(16, 0.0f);  // an all-zero row (e.g. sigma of a point item) stays zero
  std::vector<uint8_t> c(16);
  float sc = encode_row(Storage::kI8, zero.data(), 16, c.data());
  std::vector<float> back(16, 1.0f);
  decode_rows(Storage::kI8, c.data(), 16, &sc, 1, 16, back.data(), 16);
  for (float v : back) EXPECT_EQ(v, 0.0f);
}

TEST(RowCodec, StreamingKernelsOverCodedRowsMatchDecodedDots) {
  const size_t dp = 272, n = 23, stride = dp;  // 272 = 8 full 32-wide steps + a 16 tail; 23 = 5x4 + 3
  const auto q = random_row(dp, 1);
  for (Storage s : {Storage::kF16, Storage::kI8}) {
    std::vector<uint8_t> codes(n * dp * code_bytes(s));
    std::vector<float> scales(n), decoded(n * dp), out(n);
    for (size_t i = 0; i < n; ++i) {
      const auto x = random_row(dp, 100 + i, 0.2);
      scales[i] = encode_row(s, x.data(), dp, codes.data() + i * dp * code_bytes(s));
    }
    decode_rows(s, codes.data(), dp * code_bytes(s), scales.data(), n, dp, decoded.data(), dp);
    if (s == Storage::kF16)
      kernels::dots_1_f16(q.data(), reinterpret_cast<const uint16_t*>(codes.data()), n, stride, dp, out.data());
    else
      kernels::dots_1_i8(q.data(), reinterpret_cast<const int8_t*>(codes.data()), scales.data(), n, stride, dp,
                         out.data());
    // The int8 kernel rounds the query to int16 (step max|q| / 32767): allow that rounding too.
    float qmax = 0;
    for (float v : q) qmax = std::max(qmax, std::fabs(v));
    for (size_t i = 0; i < n; ++i) {
      double ref = 0, xabs = 0;
      for (size_t k = 0; k < dp; ++k) ref += double(q[k]) * decoded[i * dp + k], xabs += std::fabs(decoded[i * dp + k]);
      const double q_round = s == Storage::kI8 ? xabs * qmax / 65534.0 : 0.0;
      EXPECT_NEAR(out[i], ref, 1e-4 + q_round) << storage_name(s) << " row " << i;
    }
  }
}

TEST(RowCodec, StorageNames) {
  for (Storage s : {Storage::kF32, Storage::kF16, Storage::kI8}) EXPECT_EQ(parse_storage(storage_name(s)), s);
  EXPECT_THROW(parse_storage("int4"), Error);
}

}  // namespace
}  // namespace clasp::index
