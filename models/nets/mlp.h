// A plain multi-layer perceptron: Linear -> act -> Linear -> act -> ... -> Linear (no activation
// after the last layer). x (N, dims[0]) -> y (N, dims.back()).
#pragma once

#include <string>
#include <vector>

#include "models/layers/activations.h"
#include "models/layers/linear.h"

namespace clasp::models {

template <typename S>
class MlpT {
 public:
  struct Cache {
    std::vector<typename LinearT<S>::Cache> fc;
    std::vector<Mat<S>> pre;  // pre-activations of the hidden layers
  };

  MlpT() = default;
  /// dims = {in, hidden..., out}; at least two entries.
  MlpT(const std::string& name, const std::vector<int>& dims, Activation act, Rng& rng);

  void forward(const Mat<S>& x, Mat<S>& y, Cache& cache) const;
  void backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx);
  /// As above, but the last layer's weights get `dy` while the layers below (and dx) get
  /// `dy_below` (same shape): a stop-gradient on the output columns zeroed in it.
  void backward(const Cache& cache, const Mat<S>& dy, const Mat<S>& dy_below, Mat<S>& dx);
  void collect(ParamList<S>& out);
  /// The last layer (heads set its bias, e.g. a small initial sigma).
  LinearT<S>& last() { return layers_.back(); }

 private:
  /// t = gradient at the last layer's input -> dx, through the hidden layers.
  void backward_hidden(const Cache& cache, Mat<S> t, Mat<S>& dx);

  std::vector<LinearT<S>> layers_;
  Activation act_ = Activation::kGelu;
};

extern template class MlpT<float>;
extern template class MlpT<double>;

}  // namespace clasp::models
