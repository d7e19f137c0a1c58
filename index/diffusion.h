// Diffusion re-ranking (manifold ranking, Zhou et al. 2004; Iscen et al. 2017 for retrieval):
// a sparse k-NN affinity graph over the stored items, W_ij = max(0, cos(mu_i, mu_j))^gamma for
// j among i's k nearest neighbours, symmetrised (W + W^T)/2, normalised S = D^-1/2 W D^-1/2.
// The system A = I - alpha*S (symmetric positive definite for 0 < alpha < 1) is factorised once
// with CHOLMOD (supernodal LLT). A query seeds y with the affinities of its top `seeds` items from
// the base search, and items are re-ranked by f = A^-1 y, which spreads the seeds' mass along the
// gallery's manifold. Cost: one pair of sparse triangular solves per query, O(nnz(L)).
// The reranker is a snapshot of the gallery at construction; rebuild it after adds/removes.
#pragma once

#include <Eigen/SparseCore>
#include <memory>
#include <unordered_map>
#include <vector>

#include "index/flat_index.h"

namespace clasp::index {

struct DiffusionParams {
  size_t knn = 10;      // neighbours per item in the affinity graph
  double alpha = 0.9;   // diffusion strength in (0, 1): 0 = no diffusion (f = y)
  double gamma = 3.0;   // affinity sharpening exponent
  size_t seeds = 10;    // base-search hits that seed y
};

class DiffusionReranker {
 public:
  /// Builds the graph over every item of `index` and factorises the system. Throws
  /// kInvalidArgument for bad parameters or an empty index, kInternal if CHOLMOD fails.
  DiffusionReranker(const FlatIndex& index, DiffusionParams params);
  ~DiffusionReranker();

  /// Top-k by diffusion score f (higher is better). `base` chooses the seeding search
  /// (score, modality filter); results keep that modality filter.
  std::vector<Hit> rerank(const GaussianView& query, size_t k, const SearchParams& base = {}) const;

  /// f = A^-1 y over rows (test hook); y has one entry per row.
  Eigen::VectorXd solve(const Eigen::VectorXd& y) const;
  /// The system matrix A (rows x rows, both triangles).
  const Eigen::SparseMatrix<double>& system() const { return a_; }
  /// Row of an item id (rows are FlatIndex rows at construction).
  size_t rows() const { return ids_.size(); }
  /// Non-zeros of the Cholesky factor (memory and per-query cost).
  size_t factor_nonzeros() const;

 private:
  struct Factor;
  const FlatIndex& index_;
  DiffusionParams p_;
  std::vector<uint64_t> ids_;
  std::unordered_map<uint64_t, uint32_t> row_of_;
  std::vector<uint8_t> modality_;
  Eigen::SparseMatrix<double> a_;
  std::unique_ptr<Factor> factor_;
};

}  // namespace clasp::index
