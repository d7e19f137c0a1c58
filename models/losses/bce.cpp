#include "models/losses/bce.h"

#include <cmath>

namespace clasp::models {

template <typename S>
Mat<S> sigmoid(const Mat<S>& x) {
  // exp of a non-positive argument only: no overflow for large |x|.
  return x.unaryExpr([](S v) {
    if (v >= 0) return S(1) / (S(1) + std::exp(-v));
    const S e = std::exp(v);
    return e / (S(1) + e);
  });
}

template <typename S>
S bce_with_logits_loss(const Mat<S>& logits, const Mat<S>& targets, Mat<S>* dlogits) {
  CLASP_CHECK(logits.rows() == targets.rows() && logits.cols() == targets.cols() &&
                  logits.size() > 0,
              "bce: shapes (", logits.rows(), ",", logits.cols(), ") and (", targets.rows(), ",",
              targets.cols(), ") must match and be non-empty");
  CLASP_CHECK(logits.allFinite() && targets.allFinite(), "bce: non-finite input");
  CLASP_CHECK(targets.minCoeff() >= S(0) && targets.maxCoeff() <= S(1),
              "bce: targets must lie in [0, 1]");
  const S n = static_cast<S>(logits.size());
  const auto x = logits.array();
  const auto y = targets.array();
  const S loss =
      (x.max(S(0)) - x * y + (S(1) + (-x.abs()).exp()).log()).sum() / n;
  if (dlogits) *dlogits = (sigmoid<S>(logits).array() - y).matrix() / n;
  return loss;
}

template Mat<float> sigmoid<float>(const Mat<float>&);
template Mat<double> sigmoid<double>(const Mat<double>&);
template float bce_with_logits_loss<float>(const Mat<float>&, const Mat<float>&, Mat<float>*);
template double bce_with_logits_loss<double>(const Mat<double>&, const Mat<double>&, Mat<double>*);

}  // namespace clasp::models
