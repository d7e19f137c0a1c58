// GCC 12 warns inside its own AVX-512 intrinsics as Eigen instantiates them; not our code.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "index/diffusion.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "tests/index/test_data.h"

namespace clasp::index {
namespace {

using testing::make_items;

// Builds A = I - alpha * D^-1/2 W D^-1/2 densely from the definition in diffusion.h, with a naive
// double-precision k-NN, as the reference for the sparse CHOLMOD path.
Eigen::MatrixXd dense_system(const std::vector<Item>& items, const DiffusionParams& p) {
  const size_t n = items.size();
  Eigen::MatrixXd cosm(n, n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      cosm(i, j) = score_reference(Score::kCosine, items[i].view(), items[j].view(), items[j].id);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::pair<double, size_t>> order;
    for (size_t j = 0; j < n; ++j) order.emplace_back(cosm(i, j), j);
    std::sort(order.begin(), order.end(), [](auto& a, auto& b) { return a.first > b.first; });
    for (size_t r = 0; r < p.knn + 1 && r < n; ++r) {
      const size_t j = order[r].second;
      if (j == i || order[r].first <= 0) continue;
      const double a = 0.5 * std::pow(order[r].first, p.gamma);
      w(i, j) += a;
      w(j, i) += a;
    }
  }
  Eigen::VectorXd dinv(n);
  for (size_t i = 0; i < n; ++i) dinv[i] = w.row(i).sum() > 0 ? 1.0 / std::sqrt(w.row(i).sum()) : 0.0;
  return Eigen::MatrixXd::Identity(n, n) - p.alpha * dinv.asDiagonal() * w * dinv.asDiagonal();
}

TEST(Diffusion, SparseCholmodSolveMatchesDenseSolve) {
  const auto items = make_items(80, 12, 4, 3);  // low-rank: a real manifold structure
  FlatIndex index(12);
  index.add_batch(items);
  DiffusionParams p;
  p.knn = 6;
  p.alpha = 0.85;
  DiffusionReranker dr(index, p);
  const Eigen::MatrixXd a = dense_system(items, p);
  const Eigen::MatrixXd as = Eigen::MatrixXd(dr.system());
  EXPECT_LT((a - as).cwiseAbs().maxCoeff(), 1e-5);  // float k-NN scores vs double reference
  EXPECT_LT((as - as.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(dr.factor_nonzeros(), 0u);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(80);
  y[3] = 1.0;
  y[17] = 0.5;
  const Eigen::VectorXd f = dr.solve(y);
  const Eigen::VectorXd fd = as.ldlt().solve(y);
  EXPECT_LT((f - fd).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, fd.cwiseAbs().maxCoeff()));
  EXPECT_LT((a * f - y).norm(), 1e-4);
  // Diffusion spreads mass: graph neighbours of a seed get a positive score.
  EXPECT_GT((f.array() > 1e-9).count(), 2);
}

TEST(Diffusion, RerankOrdersByTheDenseSolution) {
  const auto items = make_items(60, 10, 9, 3);
  FlatIndex index(10);
  index.add_batch(items);
  DiffusionParams p;
  p.knn = 5;
  p.seeds = 4;
  DiffusionReranker dr(index, p);
  const auto& q = items[7];
  const auto hits = dr.rerank(q.view(), 10);
  ASSERT_EQ(hits.size(), 10u);
  // Recompute y exactly as documented and solve densely.
  const auto seeds = index.search_one(q.view(), p.seeds);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(60);
  const double hi = seeds.front().score, lo = seeds.back().score;
  for (const Hit& h : seeds) y[h.id] = std::pow(0.1 + 0.9 * (h.score - lo) / (hi - lo), p.gamma);
  const Eigen::VectorXd fd = Eigen::MatrixXd(dr.system()).ldlt().solve(y);
  for (size_t r = 0; r < hits.size(); ++r) {
    EXPECT_NEAR(hits[r].score, fd[hits[r].id], 1e-6);
    if (r) {
      EXPECT_GE(hits[r - 1].score, hits[r].score);
    }
  }
  // No item outside the returned ten beats the tenth.
  for (size_t i = 0; i < 60; ++i)
    if (std::none_of(hits.begin(), hits.end(), [&](const Hit& h) { return h.id == i; })) {
      EXPECT_LE(fd[i], hits.back().score + 1e-9);
    }
  SearchParams text;
  text.modality = Modality::kText;
  for (const Hit& h : dr.rerank(q.view(), 5, text)) EXPECT_EQ(h.id % 2, 1u);
}

TEST(Diffusion, RefusesBadParameters) {
  FlatIndex index(4);
  DiffusionParams p;
  EXPECT_THROW(DiffusionReranker(index, p), Error);  // empty
  index.add_batch(make_items(10, 4, 1));
  p.alpha = 1.0;
  EXPECT_THROW(DiffusionReranker(index, p), Error);
  p.alpha = 0.5;
  p.knn = 0;
  EXPECT_THROW(DiffusionReranker(index, p), Error);
}

}  // namespace
}  // namespace clasp::index
