#include "models/layers/l2_normalize.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(L2Normalize, UnitRowsAndGradCheck) {
  MatD x = test::random_matrix(4, 5, 1, 3.0), r = test::random_matrix(4, 5, 2), y, dx;
  L2NormalizeCache<double> c;
  l2_normalize_forward(x, y, c);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(y.row(i).norm(), 1.0, 1e-12);
  l2_normalize_backward(c, r, dx);
  auto loss = [&] {
    MatD out;
    L2NormalizeCache<double> cc;
    l2_normalize_forward(x, out, cc);
    return test::weighted_sum(out, r);
  };
  const auto res = test::gradcheck(loss, {test::target("x", x, dx)});
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
