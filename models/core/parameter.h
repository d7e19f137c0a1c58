// A trainable tensor: its value, the gradient accumulated by backward passes, and the AdamW
// moments. Layers own their Parameters as members and list them through `collect`; the optimizer
// and the checkpoint code walk that list by name.
#pragma once

#include <string>
#include <vector>

#include "common/rng.h"
#include "models/core/tensor.h"

namespace clasp::models {

template <typename S>
struct Parameter {
  std::string name;  // unique dotted path, e.g. "text.block0.attn.qkv.weight"
  Mat<S> value;
  Mat<S> grad;  // same shape as value; backward passes ADD into it
  Mat<S> m, v;  // AdamW first/second moments (allocated lazily by the optimizer)
  bool decay = true;  // AdamW weight decay applies (off for biases, norms, embeddings)

  Parameter() = default;
  Parameter(std::string n, int rows, int cols, bool decay_ = true)
      : name(std::move(n)), value(Mat<S>::Zero(rows, cols)), grad(Mat<S>::Zero(rows, cols)),
        decay(decay_) {}

  void zero_grad() { grad.setZero(); }
  Eigen::Index size() const { return value.size(); }

  /// Fills value with N(0, stddev^2) from `rng` (fixed seeds make initialisation reproducible).
  void init_normal(Rng& rng, double stddev) {
    for (Eigen::Index i = 0; i < value.size(); ++i)
      value.data()[i] = static_cast<S>(rng.normal(0.0, stddev));
  }
};

template <typename S>
using ParamList = std::vector<Parameter<S>*>;

/// Zeroes every gradient in `params`.
template <typename S>
void zero_grads(const ParamList<S>& params) {
  for (auto* p : params) p->zero_grad();
}

}  // namespace clasp::models
