#include "models/layers/embedding.h"

#include <gtest/gtest.h>

#include "tests/support/gradcheck.h"

namespace clasp::models {
namespace {

TEST(Embedding, LooksUpRowsAndChecksIds) {
  Rng rng(1);
  EmbeddingT<double> emb("emb", 5, 3, rng);
  std::vector<int> ids{4, 0, 4};
  MatD y;
  typename EmbeddingT<double>::Cache c;
  emb.forward(ids, y, c);
  EXPECT_EQ(y.row(0), emb.table().value.row(4));
  EXPECT_EQ(y.row(1), emb.table().value.row(0));
  std::vector<int> bad{5};
  EXPECT_THROW(emb.forward(bad, y, c), Error);
  std::vector<int> neg{-1};
  EXPECT_THROW(emb.forward(neg, y, c), Error);
}

TEST(Embedding, GradCheck) {
  Rng rng(2);
  EmbeddingT<double> emb("emb", 6, 4, rng);
  std::vector<int> ids{1, 3, 1, 5, 0};  // a repeated id: gradients must add up
  MatD r = test::random_matrix(5, 4, 9), y;
  typename EmbeddingT<double>::Cache c;
  emb.forward(ids, y, c);
  emb.backward(c, r);
  ParamList<double> params;
  emb.collect(params);
  auto loss = [&] {
    MatD out;
    typename EmbeddingT<double>::Cache cc;
    emb.forward(ids, out, cc);
    return test::weighted_sum(out, r);
  };
  const auto res = test::gradcheck(loss, test::param_targets(params));
  EXPECT_TRUE(res.ok) << res.worst;
}

}  // namespace
}  // namespace clasp::models
