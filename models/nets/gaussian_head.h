// The 3-layer MLP head shared by both encoders: pooled features (N, d_model) -> a Gaussian
// embedding (mean (N, D), sigma (N, D)).
//   h = MLP(x) (N, 2D); mu = h[:, :D], L2-normalised when normalize_mean; sigma = f(h[:, D:])
// The sigma half of the last bias starts at `sigma_init_raw` so training starts with small,
// uniform uncertainty (softplus(-3) ~ 0.05) instead of sigma ~ 0.7 that would drown the means.
// With `sigma_detach` the sigma half's gradient trains only the last layer's sigma columns and
// stops there (a stop-gradient on h): the loss on sigma cannot reshape the features the mean is
// read from, while sigma stays a learned function of each item's features.
#pragma once

#include <string>

#include "models/layers/l2_normalize.h"
#include "models/losses/gaussian.h"
#include "models/nets/mlp.h"

namespace clasp::models {

struct GaussianHeadConfig {
  int in_dim = 64;
  int hidden = 128;
  int embed_dim = 64;
  SigmaKind sigma = SigmaKind::kSoftplus;
  bool normalize_mean = true;
  double sigma_init_raw = -3.0;
  bool sigma_detach = false;
};

template <typename S>
struct GaussianOut {
  Mat<S> mu;     // (N, D)
  Mat<S> sigma;  // (N, D), > 0
};

template <typename S>
class GaussianHeadT {
 public:
  struct Cache {
    typename MlpT<S>::Cache mlp;
    Mat<S> raw_sigma;
    L2NormalizeCache<S> norm;
  };

  GaussianHeadT() = default;
  GaussianHeadT(const std::string& name, const GaussianHeadConfig& config, Rng& rng);

  void forward(const Mat<S>& x, GaussianOut<S>& out, Cache& cache) const;
  /// dmu, dsigma (N, D) -> dx (N, in_dim).
  void backward(const Cache& cache, const Mat<S>& dmu, const Mat<S>& dsigma, Mat<S>& dx);
  void collect(ParamList<S>& out) { mlp_.collect(out); }

 private:
  GaussianHeadConfig config_;
  MlpT<S> mlp_;
};

extern template class GaussianHeadT<float>;
extern template class GaussianHeadT<double>;

}  // namespace clasp::models
