#include "index/eval.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "index/flat_index.h"

namespace clasp::index {
namespace {

// Items on the unit circle in 2-D so every ranking is known by hand.
Item at(uint64_t id, double angle, const std::string& label) {
  Item it;
  it.id = id;
  it.mean = {float(std::cos(angle)), float(std::sin(angle))};
  it.sigma = {0.1f, 0.1f};
  it.meta.label = label;
  return it;
}

TEST(Eval, RecallAndMapOnAKnownRanking) {
  FlatIndex index(2);
  // Angles 0, 0.1, 0.2, 0.3, 0.4: labels A B A B B.
  index.add(at(0, 0.0, "A"));
  index.add(at(1, 0.1, "B"));
  index.add(at(2, 0.2, "A"));
  index.add(at(3, 0.3, "B"));
  index.add(at(4, 0.4, "B"));
  const std::vector<float> q0{1.0f, 0.0f};  // ranking 0 1 2 3 4
  const float c = float(std::cos(0.4)), s = float(std::sin(0.4));
  const std::vector<float> q1{c, s};  // ranking 4 3 2 1 0
  std::vector<EvalQuery> qs{{{q0, {}}, 2, "A"}, {{q1, {}}, 0, "A"}};
  const auto r = evaluate(index, qs, {1, 3, 5}, {}, 5);
  // Strict: target 2 is rank 3 for q0; target 0 is rank 5 for q1.
  EXPECT_DOUBLE_EQ(r.recall_strict[0], 0.0);
  EXPECT_DOUBLE_EQ(r.recall_strict[1], 0.5);
  EXPECT_DOUBLE_EQ(r.recall_strict[2], 1.0);
  // Semantic (label A): q0 hits at rank 1; q1 first A at rank 3.
  EXPECT_DOUBLE_EQ(r.recall_semantic[0], 0.5);
  EXPECT_DOUBLE_EQ(r.recall_semantic[1], 1.0);
  // AP q0: A at ranks 1 and 3 -> (1/1 + 2/3) / 2; q1: A at ranks 3 and 5 -> (1/3 + 2/5) / 2.
  EXPECT_NEAR(r.map, ((1.0 + 2.0 / 3) / 2 + (1.0 / 3 + 2.0 / 5) / 2) / 2, 1e-12);
  EXPECT_EQ(r.queries, 2u);
  EXPECT_THROW(evaluate(index, qs, {}, {}, 5), Error);
  EXPECT_THROW(evaluate(index, qs, {10}, {}, 5), Error);
}

}  // namespace
}  // namespace clasp::index
