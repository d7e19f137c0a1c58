// The shared finite-difference gradient checker for every layer, loss and network test.
//
// Usage: make the thing under test compute a scalar loss in double (layers are templated on the
// scalar; instantiate them with double), run its backward once to get analytic gradients, then
// hand the loss as a closure plus the (value, analytic gradient) pairs to gradcheck(). Each
// checked coordinate is perturbed by +-eps (central difference, O(eps^2) error) and
//   rel = |analytic - numeric| / max(|analytic| + |numeric|, abs_floor)
// must stay below rel_tol, unless |analytic - numeric| <= abs_tol (round-off around a true
// zero). Big tensors are sampled (max_coords per target, seeded); kinks (ReLU at 0, max) are
// skipped through `skip`.
//
// For a layer y = f(x), the standard trick is loss = sum(y .* R) with fixed random R, so that
// dy = R is the upstream gradient: see weighted_sum() below.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "models/core/parameter.h"

namespace clasp::test {

struct GradTarget {
  std::string name;
  double* value = nullptr;       // perturbed in place (restored after each probe)
  const double* grad = nullptr;  // analytic gradient, same length
  size_t size = 0;
};

struct GradCheckOptions {
  double eps = 1e-5;          // central-difference step
  double rel_tol = 1e-5;      // asserted bound on the relative error
  double abs_floor = 1e-7;    // denominators below this count as this (near-zero gradients)
  double abs_tol = 1e-8;      // |analytic - numeric| below this passes outright (exact zeros,
                              // e.g. a key bias under softmax, differ from round-off only)
  size_t max_coords = 80;     // per target; larger tensors are subsampled
  uint64_t seed = 1234;       // which coordinates get sampled
  /// Return true to skip coordinate `index` of target `name` (e.g. a ReLU input near 0).
  std::function<bool(const std::string& name, size_t index)> skip;
};

struct GradCheckResult {
  bool ok = true;
  double max_rel_error = 0.0;
  size_t checked = 0;
  std::string worst;  // "name[index]: analytic a, numeric n" of the worst coordinate
};

/// Compares the analytic gradients in `targets` with central differences of `loss`.
GradCheckResult gradcheck(const std::function<double()>& loss,
                          const std::vector<GradTarget>& targets,
                          const GradCheckOptions& options = {});

/// A target for a double matrix and its gradient (same shape).
GradTarget target(const std::string& name, models::MatD& value, const models::MatD& grad);
/// Targets for every parameter in `params` (value and accumulated grad).
std::vector<GradTarget> param_targets(const models::ParamList<double>& params);

/// sum(y .* r): the scalar loss whose upstream gradient is r.
double weighted_sum(const models::MatD& y, const models::MatD& r);
/// A fixed random (rows, cols) matrix with entries ~ N(0, 1) from `seed`.
models::MatD random_matrix(long rows, long cols, uint64_t seed, double scale = 1.0);

}  // namespace clasp::test
