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
  Mat<S> t;
  layers_.back().backward(c.fc.back(), dy, t);
  backward_hidden(c, std::move(t), dx);
}

template <typename S>
void MlpT<S>::backward(const Cache& c, const Mat<S>& dy, const Mat<S>& dy_below, Mat<S>& dx) {
  CLASP_CHECK(dy_below.rows() == dy.rows() && dy_below.cols() == dy.cols(),
              "MLP backward: dy_below must have dy's shape");
  Mat<S> t;
  layers_.back().backward(c.fc.back(), dy, t);  // dW, db from the whole dy
  t.noalias() = dy_below * layers_.back().weight().value.transpose();
  backward_hidden(c, std::move(t), dx);
}

template <typename S>
void MlpT<S>::backward_hidden(const Cache& c, Mat<S> t, Mat<S>& dx) {
  Mat<S> g;
  for (size_t i = layers_.size() - 1; i-- > 0;) {
    activation_backward(act_, c.pre[i], t, g);
    layers_[i].backward(c.fc[i], g, t);
  }
  dx = std::move(t);
}

template <typename S>
void MlpT<S>::collect(ParamList<S>& out) {
  for (auto& l : layers_) l.collect(out);
}

template class MlpT<float>;
template class MlpT<double>;

}  // namespace clasp::models
