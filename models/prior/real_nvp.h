// The behaviour prior: a conditional RealNVP (Dinh et al.; as ReSkill's rnvp.py, notes section 11)
// over behaviour embeddings z (N, D) conditioned on the start state s_0 (N, Dc), with a standard
// Gaussian base. f maps data to latent, g = f(z; s_0); sampling inverts it, z = f^-1(g; s_0).
//
// Coupling layer l splits z into a kept part a and a transformed part b (even l: a = the first
// floor(D/2) columns; odd l: a = the last ceil(D/2), so successive layers alternate halves):
//   h = [a, s_0]                       (N, |a| + Dc)
//   s = tanh(MLP_s(h)),  t = MLP_t(h)  (N, |b|) each; the tanh bounds the log-scale (ReSkill)
//   y = [a, b * exp(s) + t]            log|det dy/dz| = sum_j s_j   (per row)
// log p(z | s_0) = log N(f(z); 0, I) + sum_l sum_j s_lj (- sum_j log_scale_j with the optional
// standardisation layer in front, RealNvpConfig::standardise).
// Differences from ReSkill: GELU instead of LeakyReLU (smooth for gradient checks) and hidden
// width in the config (ReSkill: 512) sized for 2 cores.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "models/nets/mlp.h"

namespace clasp::prior {

template <typename S>
using Mat = models::Mat<S>;
template <typename S>
using ColVec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

struct RealNvpConfig {
  int dim = 0;          // D, the embedding width (>= 2)
  int cond_dim = 0;     // Dc, the condition width (sim::kStateDim for s_0); 0: unconditional
  int couplings = 4;    // the paper's value
  int hidden = 128;     // MLP width (ReSkill: 512)
  int hidden_layers = 2;
  // Scale of the base Gaussian when sampling (g ~ N(0, T^2 I)); T < 1 draws from nearer the
  // mode (the "temperature" of Glow / RealNVP sampling). Training ignores it.
  double temperature = 1.0;
  // Generation only: scale each sample to unit length (the length of the embedding means).
  bool normalise = false;
  // A per-dimension affine layer before the couplings, x = (z - shift) * exp(-log_scale), set
  // from the data (init_standardisation: mean and sd) and then trained (Glow's ActNorm). The
  // couplings' log-scales are tanh-bounded, so without it the flow cannot contract to data
  // whose spread is far from 1 per dimension (unit-length embeddings: about 1/sqrt(D)).
  bool standardise = false;
};

template <typename S>
class RealNvpT {
 public:
  struct CouplingCache {
    Mat<S> b, s, t;  // (N, |b|): transformed input part, bounded log-scale, shift
    typename models::MlpT<S>::Cache s_net, t_net;
  };
  struct Cache {
    std::vector<CouplingCache> layers;
    Mat<S> centred;  // standardise: z - shift
    int rows = 0;
  };

  RealNvpT() = default;
  RealNvpT(const std::string& name, const RealNvpConfig& config, Rng& rng);

  /// z (N, D), cond (N, Dc) -> g (N, D) and log|det df/dz| per row (N).
  void forward(const Mat<S>& z, const Mat<S>& cond, Mat<S>& g, ColVec<S>& log_det,
               Cache& cache) const;
  /// Given dL/dg (N, D) and dL/dlog_det (N), accumulates parameter gradients and writes dz
  /// (N, D) and dcond (N, Dc) (either may be nullptr).
  void backward(const Cache& cache, const Mat<S>& dg, const ColVec<S>& dlog_det, Mat<S>* dz,
                Mat<S>* dcond);
  /// g (N, D), cond (N, Dc) -> z = f^-1(g; cond).
  void inverse(const Mat<S>& g, const Mat<S>& cond, Mat<S>& z) const;

  /// log p(z | cond) per row (N), in nats.
  ColVec<S> log_prob(const Mat<S>& z, const Mat<S>& cond) const;
  /// N samples z = f^-1(g; cond), g ~ N(0, T^2 I) from `rng` with T = config().temperature;
  /// cond has N rows.
  Mat<S> sample(const Mat<S>& cond, Rng& rng) const {
    return sample(cond, rng, config_.temperature);
  }
  /// The same with an explicit temperature T > 0 (else clasp::Error).
  Mat<S> sample(const Mat<S>& cond, Rng& rng, double temperature) const;

  /// standardise: sets shift and log_scale to the mean and log sd of `z` (N >= 2, D) per
  /// dimension (sd floored at 1e-6), so that the couplings start on standardised data.
  void init_standardisation(const Mat<S>& z);

  void collect(models::ParamList<S>& out);
  const RealNvpConfig& config() const { return config_; }

 private:
  struct Coupling {
    models::MlpT<S> s_net, t_net;
    bool kept_first = true;  // a = leftCols (even layers) or rightCols (odd layers)
    int kept = 0;            // |a|
  };
  void check_inputs(const Mat<S>& x, const Mat<S>& cond, const char* what) const;
  Mat<S> net_input(const Coupling& c, const Mat<S>& x, const Mat<S>& cond) const;

  RealNvpConfig config_;
  std::vector<Coupling> layers_;
  models::Parameter<S> shift_, log_scale_;  // (1, D), only when config_.standardise
};

extern template class RealNvpT<float>;
extern template class RealNvpT<double>;
using RealNvp = RealNvpT<float>;

/// Negative log-likelihood mean_n -log p(z_n | cond_n) (the training loss; the paper prints it
/// with the wrong sign). Accumulates parameter gradients; writes dz when given.
template <typename S>
S nll_loss(RealNvpT<S>& flow, const Mat<S>& z, const Mat<S>& cond,
           std::type_identity_t<Mat<S>>* dz);

}  // namespace clasp::prior
