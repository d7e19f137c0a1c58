#include "models/nets/mlp.h"

namespace clasp::models {

template <typename S>
MlpT<S>::MlpT(const std::string& name, const std::vector<int>& dims, Activation act, Rng& rng)
    : act_(act) {
  CLASP_CHECK(dims.size() >= 2, "MLP ", name, " needs at least input and output sizes");
  for (size_t i = 0; i + 1 < dims.size(); ++i)
    layers_.emplace_back(name + ".fc" + std::to_string(i), dims[i], dims[i + 1], rng);
}

template <typename S>
void MlpT<S>::forward(const Mat<S>& x, Mat<S>& y, Cache& c) const {
  const size_t n = layers_.size();
  c.fc.resize(n);
  c.pre.resize(n - 1);
  Mat<S> h = x;
  for (size_t i = 0; i < n; ++i) {
    if (i + 1 == n) {
      layers_[i].forward(h, y, c.fc[i]);
    } else {
      layers_[i].forward(h, c.pre[i], c.fc[i]);
      activation_forward(act_, c.pre[i], h);
    }
  }
}

template <typename S>
void MlpT<S>::backward(const Cache& c, const Mat<S>& dy, Mat<S>& dx) {
  Mat<S> g = dy, t;
  for (size_t i = layers_.size(); i-- > 0;) {
    layers_[i].backward(c.fc[i], g, t);
    if (i > 0)
      activation_backward(act_, c.pre[i - 1], t, g);
    else
      dx = std::move(t);
  }
}

template <typename S>
void MlpT<S>::collect(ParamList<S>& out) {
  for (auto& l : layers_) l.collect(out);
}

template class MlpT<float>;
template class MlpT<double>;

}  // namespace clasp::models
