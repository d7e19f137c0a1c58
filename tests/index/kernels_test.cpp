#include "index/kernels.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/rng.h"

namespace clasp::index::kernels {
namespace {

double ref_dot(const float* a, const float* b, size_t w) {
  double s = 0;
  for (size_t k = 0; k < w; ++k) s += double(a[k]) * b[k];
  return s;
}

struct Data {
  size_t n, b, width, stride;
  std::vector<float> rows, q;
};

Data make(size_t n, size_t b, size_t width, uint64_t seed) {
  Data d{n, b, width, width + 16, {}, {}};
  Rng rng(seed);
  d.rows.resize(n * d.stride);
  d.q.resize(b * width);
  for (auto& v : d.rows) v = static_cast<float>(rng.normal());
  for (auto& v : d.q) v = static_cast<float>(rng.normal());
  return d;
}

TEST(Kernels, Dots1MatchesReference) {
  for (size_t width : {16, 32, 48, 256, 528}) {
    const Data d = make(23, 1, width, width);
    std::vector<float> out(d.n);
    dots_1(d.q.data(), d.rows.data(), d.n, d.stride, width, out.data());
    for (size_t i = 0; i < d.n; ++i)
      EXPECT_NEAR(out[i], ref_dot(d.q.data(), d.rows.data() + i * d.stride, width), 1e-3) << width << " " << i;
  }
}

TEST(Kernels, DotsMultiMatchesReference) {
  for (size_t b : {2, 7, 16, 17, 31, 40}) {
    const size_t width = 64;
    const Data d = make(9, b, width, b);
    std::vector<float> out(d.n * b);
    dots_multi(d.q.data(), b, width, d.rows.data(), d.n, d.stride, width, out.data());
    for (size_t i = 0; i < d.n; ++i)
      for (size_t j = 0; j < b; ++j)
        EXPECT_NEAR(out[i * b + j], ref_dot(d.q.data() + j * width, d.rows.data() + i * d.stride, width), 1e-3)
            << "b=" << b << " row " << i << " query " << j;
  }
}

TEST(Kernels, Tile32MatchesReference) {
  for (size_t b : {32, 20}) {
    const size_t width = 48, n = 29;  // 29 rows: two 12-row steps and a 5-row tail
    const Data d = make(n, b, width, 7 + b);
    std::vector<float> qt(width * 32), out(n * 32);
    pack_tile32(d.q.data(), b, width, width, qt.data());
    dots_tile32(qt.data(), d.rows.data(), n, d.stride, width, out.data());
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < 32; ++j) {
        const double ref = j < b ? ref_dot(d.q.data() + j * width, d.rows.data() + i * d.stride, width) : 0.0;
        EXPECT_NEAR(out[i * 32 + j], ref, 1e-3) << "row " << i << " query " << j;
      }
  }
}

}  // namespace
}  // namespace clasp::index::kernels
