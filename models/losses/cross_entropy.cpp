#include "models/losses/cross_entropy.h"

#include <cmath>

namespace clasp::models {

template <typename S>
S cross_entropy_forward(const Mat<S>& logits, std::span<const int> targets, int ignore_index,
                        CrossEntropyCache<S>& c) {
  CLASP_CHECK(static_cast<Eigen::Index>(targets.size()) == logits.rows(), "cross entropy: ",
              targets.size(), " targets for ", logits.rows(), " rows");
  const Eigen::Index n = logits.rows(), v = logits.cols();
  c.probs.resize(n, v);
  c.targets.assign(targets.begin(), targets.end());
  c.ignore_index = ignore_index;
  c.count = 0;
  S loss = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int t = targets[static_cast<size_t>(i)];
    const S mx = logits.row(i).maxCoeff();
    c.probs.row(i) = (logits.row(i).array() - mx).exp();
    const S sum = c.probs.row(i).sum();
    c.probs.row(i) /= sum;
    if (t == ignore_index) continue;
    CLASP_CHECK(t >= 0 && t < v, "cross entropy: target ", t, " outside [0, ", v, ")");
    loss += -(logits(i, t) - mx - std::log(sum));
    ++c.count;
  }
  return c.count ? loss / static_cast<S>(c.count) : S(0);
}

template <typename S>
void cross_entropy_backward(const CrossEntropyCache<S>& c, Mat<S>& d) {
  d = c.probs;
  const S inv = c.count ? S(1) / static_cast<S>(c.count) : S(0);
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    const int t = c.targets[static_cast<size_t>(i)];
    if (t == c.ignore_index) {
      d.row(i).setZero();
      continue;
    }
    d(i, t) -= S(1);
    d.row(i) *= inv;
  }
}

template float cross_entropy_forward<float>(const Mat<float>&, std::span<const int>, int,
                                            CrossEntropyCache<float>&);
template double cross_entropy_forward<double>(const Mat<double>&, std::span<const int>, int,
                                              CrossEntropyCache<double>&);
template void cross_entropy_backward<float>(const CrossEntropyCache<float>&, Mat<float>&);
template void cross_entropy_backward<double>(const CrossEntropyCache<double>&, Mat<double>&);

}  // namespace clasp::models
