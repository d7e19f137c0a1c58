// Gaussian embeddings: a head's raw output h (N, 2D) is split into a mean and a sigma, a sample is
// drawn by reparameterisation, and an optional KL to N(0, I) regularises it (VIB, as in PCME).
//   mu    = h[:, :D]                               (optionally L2-normalised by the caller)
//   sigma = softplus(h[:, D:]) + kSigmaFloor        or exp(h[:, D:]) (SigmaKind)
//   z     = mu + eps * sigma,  eps ~ N(0, I)       (N, D)
// Backward of the sample: dmu += dz, dsigma += dz * eps.
#pragma once

#include "common/rng.h"
#include "models/core/tensor.h"

namespace clasp::models {

enum class SigmaKind { kSoftplus, kExp };
/// Smallest sigma a softplus head can produce: keeps log(sigma) finite in the KL term.
inline constexpr double kSigmaFloor = 1e-4;

/// sigma (N, D) from the raw log-sigma-ish head columns raw (N, D).
template <typename S>
void sigma_forward(SigmaKind kind, const Mat<S>& raw, Mat<S>& sigma);
/// draw (N, D) -> draw_raw, given the forward's raw and sigma.
template <typename S>
void sigma_backward(SigmaKind kind, const Mat<S>& raw, const Mat<S>& sigma, const Mat<S>& dsigma,
                    Mat<S>& draw);

/// eps (N, D) ~ N(0, I) from rng (row-major order, so a seed fixes the sample).
template <typename S>
Mat<S> standard_normal(Eigen::Index rows, Eigen::Index cols, Rng& rng);

/// z = mu + eps * sigma.
template <typename S>
void reparam_forward(const Mat<S>& mu, const Mat<S>& sigma, const Mat<S>& eps, Mat<S>& z);
/// Accumulates dmu += dz and dsigma += dz * eps.
template <typename S>
void reparam_backward(const Mat<S>& eps, const Mat<S>& dz, Mat<S>& dmu, Mat<S>& dsigma);

/// KL(N(mu, sigma^2) || N(0, I)) summed over D, averaged over N. Accumulates its gradient times
/// `weight` into dmu, dsigma (pass weight 0 to skip) and returns the unweighted value.
template <typename S>
S kl_standard_normal(const Mat<S>& mu, const Mat<S>& sigma, S weight, Mat<S>* dmu,
                     Mat<S>* dsigma);

}  // namespace clasp::models
