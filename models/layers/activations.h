// Element-wise activations as free functions (no parameters, no virtual calls). Forward reads x
// and writes y (same shape); backward reads the cached INPUT x and writes dx = dy * f'(x).
//   GELU (tanh approximation): y = 0.5 x (1 + tanh(k (x + 0.044715 x^3))), k = sqrt(2/pi)
//   ReLU: y = max(x, 0), f'(0) taken as 0 (a kink: gradient checks skip |x| < eps)
//   tanh: y = tanh(x), f' = 1 - y^2
//   softplus: y = log(1 + e^x), f' = sigmoid(x) (used for Gaussian sigma heads)
#pragma once

#include <string_view>

#include "models/core/tensor.h"

namespace clasp::models {

enum class Activation { kGelu, kRelu, kTanh, kIdentity };

/// "gelu" | "relu" | "tanh" | "identity"; anything else is a caller error.
Activation parse_activation(std::string_view name);

template <typename S>
void activation_forward(Activation a, const Mat<S>& x, Mat<S>& y);
/// dx = dy * f'(x); x is the forward input. dx may alias dy.
template <typename S>
void activation_backward(Activation a, const Mat<S>& x, const Mat<S>& dy, Mat<S>& dx);

template <typename S>
void softplus_forward(const Mat<S>& x, Mat<S>& y);
template <typename S>
void softplus_backward(const Mat<S>& x, const Mat<S>& dy, Mat<S>& dx);

}  // namespace clasp::models
