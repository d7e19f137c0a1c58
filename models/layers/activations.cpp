#include "models/layers/activations.h"

#include <cmath>

namespace clasp::models {

Activation parse_activation(std::string_view name) {
  if (name == "gelu") return Activation::kGelu;
  if (name == "relu") return Activation::kRelu;
  if (name == "tanh") return Activation::kTanh;
  if (name == "identity") return Activation::kIdentity;
  CLASP_CHECK(false, "unknown activation '", name, "' (gelu, relu, tanh, identity)");
  return Activation::kIdentity;
}

namespace {
constexpr double kGeluK = 0.7978845608028654;  // sqrt(2 / pi)
constexpr double kGeluC = 0.044715;
}  // namespace

template <typename S>
void activation_forward(Activation a, const Mat<S>& x, Mat<S>& y) {
  y.resize(x.rows(), x.cols());
  const S k = static_cast<S>(kGeluK), c = static_cast<S>(kGeluC);
  switch (a) {
    case Activation::kGelu:
      y = (x.array() * S(0.5) *
           (S(1) + (k * (x.array() + c * x.array().cube())).tanh()))
              .matrix();
      break;
    case Activation::kRelu:
      y = x.cwiseMax(S(0));
      break;
    case Activation::kTanh:
      y = x.array().tanh().matrix();
      break;
    case Activation::kIdentity:
      y = x;
      break;
  }
}

template <typename S>
void activation_backward(Activation a, const Mat<S>& x, const Mat<S>& dy, Mat<S>& dx) {
  const S k = static_cast<S>(kGeluK), c = static_cast<S>(kGeluC);
  switch (a) {
    case Activation::kGelu: {
      const auto u = (k * (x.array() + c * x.array().cube())).eval();
      const auto t = u.tanh().eval();
      const auto du = (k * (S(1) + S(3) * c * x.array().square())).eval();
      const auto d = (S(0.5) * (S(1) + t) + S(0.5) * x.array() * (S(1) - t.square()) * du).eval();
      dx = (dy.array() * d).matrix();
      break;
    }
    case Activation::kRelu:
      dx = (dy.array() * (x.array() > S(0)).template cast<S>()).matrix();
      break;
    case Activation::kTanh:
      dx = (dy.array() * (S(1) - x.array().tanh().square())).matrix();
      break;
    case Activation::kIdentity:
      dx = dy;
      break;
  }
}

template <typename S>
void softplus_forward(const Mat<S>& x, Mat<S>& y) {
  // log(1 + e^x) = max(x, 0) + log1p(e^-|x|): no overflow for large |x|.
  y = (x.array().max(S(0)) + (-x.array().abs()).exp().log1p()).matrix();
}

template <typename S>
void softplus_backward(const Mat<S>& x, const Mat<S>& dy, Mat<S>& dx) {
  dx = (dy.array() / (S(1) + (-x.array()).exp())).matrix();
}

#define CLASP_INSTANTIATE(S)                                                               \
  template void activation_forward<S>(Activation, const Mat<S>&, Mat<S>&);                 \
  template void activation_backward<S>(Activation, const Mat<S>&, const Mat<S>&, Mat<S>&); \
  template void softplus_forward<S>(const Mat<S>&, Mat<S>&);                               \
  template void softplus_backward<S>(const Mat<S>&, const Mat<S>&, Mat<S>&);
CLASP_INSTANTIATE(float)
CLASP_INSTANTIATE(double)
#undef CLASP_INSTANTIATE

}  // namespace clasp::models
