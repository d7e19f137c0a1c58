// GCC 12 warns inside its own AVX-512 intrinsics as Eigen instantiates them; not our code.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "index/diffusion.h"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "common/error.h"

namespace clasp::index {

struct DiffusionReranker::Factor {
  struct Llt : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
    size_t stored() const { return m_cholmodFactor ? m_cholmodFactor->xsize : 0; }  // entries of L
  };
  Llt llt;
};

DiffusionReranker::DiffusionReranker(const FlatIndex& index, DiffusionParams params)
    : index_(index), p_(params), factor_(std::make_unique<Factor>()) {
  CLASP_CHECK(p_.alpha > 0.0 && p_.alpha < 1.0, "diffusion: alpha must be in (0, 1), got ", p_.alpha);
  CLASP_CHECK(p_.knn >= 1 && p_.seeds >= 1 && p_.gamma > 0.0, "diffusion: knn, seeds and gamma must be positive");
  const size_t n = index.size();
  CLASP_CHECK(n >= 2, "diffusion: needs at least 2 items, index has ", n);
  ids_ = index.ids();
  auto& row = row_of_;
  row.reserve(n);
  modality_.resize(n);
  std::vector<Item> items(n);
  for (size_t r = 0; r < n; ++r) {
    row[ids_[r]] = static_cast<uint32_t>(r);
    items[r] = *index.get(ids_[r]);
    modality_[r] = static_cast<uint8_t>(items[r].modality);
  }
  // k-NN of every item by cosine, one batched exact search (k+1: the item finds itself).
  std::vector<GaussianView> qv;
  qv.reserve(n);
  for (const Item& it : items) qv.push_back({it.mean, {}});
  SearchParams sp;
  sp.score = Score::kCosine;
  const auto nn = index.search(qv, std::min(n, p_.knn + 1), sp);
  std::vector<Eigen::Triplet<double>> w;
  w.reserve(2 * n * p_.knn);
  for (size_t i = 0; i < n; ++i)
    for (const Hit& h : nn[i]) {
      const uint32_t j = row.at(h.id);
      if (j == i || h.score <= 0.0f) continue;
      const double a = 0.5 * std::pow(double(h.score), p_.gamma);  // (W + W^T) / 2
      w.emplace_back(i, j, a);
      w.emplace_back(j, i, a);
    }
  Eigen::SparseMatrix<double> wm(n, n);
  wm.setFromTriplets(w.begin(), w.end());  // duplicates (mutual neighbours) are summed
  Eigen::VectorXd dinv = Eigen::VectorXd::Zero(n);
  for (int c = 0; c < wm.outerSize(); ++c) {
    double s = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(wm, c); it; ++it) s += it.value();
    dinv[c] = s > 0 ? 1.0 / std::sqrt(s) : 0.0;  // an isolated item keeps f_i = y_i
  }
  std::vector<Eigen::Triplet<double>> at;
  at.reserve(wm.nonZeros() + n);
  for (size_t i = 0; i < n; ++i) at.emplace_back(i, i, 1.0);
  for (int c = 0; c < wm.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(wm, c); it; ++it)
      at.emplace_back(it.row(), c, -p_.alpha * dinv[it.row()] * it.value() * dinv[c]);
  a_.resize(n, n);
  a_.setFromTriplets(at.begin(), at.end());
  factor_->llt.compute(a_);
  CLASP_CHECK_CODE(factor_->llt.info() == Eigen::Success, ErrorCode::kInternal,
                   "diffusion: CHOLMOD factorisation failed");
}

DiffusionReranker::~DiffusionReranker() = default;

size_t DiffusionReranker::factor_nonzeros() const {
  return factor_->llt.stored();
}

Eigen::VectorXd DiffusionReranker::solve(const Eigen::VectorXd& y) const {
  CLASP_CHECK(static_cast<size_t>(y.size()) == rows(), "diffusion: y has ", y.size(), " entries, graph has ", rows());
  return factor_->llt.solve(y);
}

std::vector<Hit> DiffusionReranker::rerank(const GaussianView& query, size_t k, const SearchParams& base) const {
  const auto seeds = index_.search_one(query, p_.seeds, base);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rows());
  // Seeds are weighted by rank-normalised base scores so any score scale works: the best seed
  // gets 1, the worst kept one a small positive weight.
  const double hi = seeds.empty() ? 0 : seeds.front().score, lo = seeds.empty() ? 0 : seeds.back().score;
  for (const Hit& h : seeds) {
    const auto it = row_of_.find(h.id);
    if (it == row_of_.end()) continue;  // added after this reranker was built
    const double t = hi > lo ? (h.score - lo) / (hi - lo) : 1.0;
    y[it->second] = std::pow(0.1 + 0.9 * t, p_.gamma);
  }
  const Eigen::VectorXd f = solve(y);
  std::vector<std::pair<double, uint32_t>> order;
  order.reserve(rows());
  const int filter = base.modality ? static_cast<int>(*base.modality) : -1;
  for (size_t r = 0; r < rows(); ++r)
    if (filter < 0 || modality_[r] == filter) order.emplace_back(f[r], static_cast<uint32_t>(r));
  const size_t kk = std::min(k, order.size());
  std::partial_sort(order.begin(), order.begin() + kk, order.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<Hit> out;
  out.reserve(kk);
  for (size_t i = 0; i < kk; ++i) out.push_back({ids_[order[i].second], static_cast<float>(order[i].first)});
  return out;
}

}  // namespace clasp::index
