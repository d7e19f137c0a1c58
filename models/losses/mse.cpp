#include "models/losses/mse.h"

namespace clasp::models {

template <typename S>
S mse_loss(const Mat<S>& pred, const Mat<S>& target, Mat<S>* dpred) {
  CLASP_CHECK(pred.rows() == target.rows() && pred.cols() == target.cols() && pred.size() > 0,
              "mse: shapes (", pred.rows(), ",", pred.cols(), ") and (", target.rows(), ",",
              target.cols(), ") must match and be non-empty");
  const Mat<S> diff = pred - target;
  const S n = static_cast<S>(pred.size());
  if (dpred) *dpred = diff * (S(2) / n);
  return diff.squaredNorm() / n;
}

template float mse_loss<float>(const Mat<float>&, const Mat<float>&, Mat<float>*);
template double mse_loss<double>(const Mat<double>&, const Mat<double>&, Mat<double>*);

}  // namespace clasp::models
