#include "models/losses/cross_entropy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(CrossEntropy, GradCheckWithIgnoredRows) {
  MatD logits = test::random_matrix(6, 5, 1, 2.0), d;
  std::vector<int> targets{0, 4, -100, 2, 2, -100};
  CrossEntropyCache<double> c;
  cross_entropy_forward(logits, targets, -100, c);
  EXPECT_EQ(c.count, 4);
  cross_entropy_backward(c, d);
  EXPECT_EQ(d.row(2).norm(), 0.0);
  auto loss = [&] {
    CrossEntropyCache<double> cc;
    return cross_entropy_forward(logits, targets, -100, cc);
  };
  const auto res = test::gradcheck(loss, {test::target("logits", logits, d)});
  EXPECT_TRUE(res.ok) << res.worst;
}

TEST(CrossEntropy, UniformLogitsGiveLogV) {
  MatD logits = MatD::Zero(3, 7);
  std::vector<int> t{1, 2, 3};
  CrossEntropyCache<double> c;
  EXPECT_NEAR(cross_entropy_forward(logits, t, -1, c), std::log(7.0), 1e-12);
  std::vector<int> bad{1, 2, 7};
  EXPECT_THROW(cross_entropy_forward(logits, bad, -1, c), Error);
  std::vector<int> short_t{1};
  EXPECT_THROW(cross_entropy_forward(logits, short_t, -1, c), Error);
}

}  // namespace
}  // namespace clasp::models
