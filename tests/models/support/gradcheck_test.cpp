// The checker itself must fail on a wrong gradient, or every gradient test is vacuous.
#include "tests/support/gradcheck.h"

#include <gtest/gtest.h>

namespace clasp::test {
namespace {

TEST(GradCheck, AcceptsRightAndRejectsWrongGradients) {
  models::MatD x = random_matrix(3, 3, 1);
  models::MatD good = 3.0 * x.array().square().matrix();  // d/dx sum(x^3)
  auto loss = [&] { return x.array().cube().sum(); };
  EXPECT_TRUE(gradcheck(loss, {target("x", x, good)}).ok);
  models::MatD bad = good;
  bad(1, 2) *= 1.01;  // a 1% error in one coordinate
  const auto res = gradcheck(loss, {target("x", x, bad)});
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.worst.find("x[5]"), std::string::npos) << res.worst;
}

TEST(GradCheck, SubsamplesAndSkips) {
  models::MatD x = random_matrix(50, 50, 2);
  models::MatD g = models::MatD::Ones(50, 50);
  auto loss = [&] { return x.sum(); };
  GradCheckOptions o;
  o.max_coords = 10;
  EXPECT_EQ(gradcheck(loss, {target("x", x, g)}, o).checked, 10u);
  o.skip = [](const std::string&, size_t) { return true; };
  EXPECT_FALSE(gradcheck(loss, {target("x", x, g)}, o).ok);  // nothing checked is not a pass
}

}  // namespace
}  // namespace clasp::test
