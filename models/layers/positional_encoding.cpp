#include "models/layers/positional_encoding.h"

#include <cmath>

namespace clasp::models {

template <typename S>
Mat<S> positional_table(int max_len, int dim) {
  Mat<S> pe(max_len, dim);
  for (int t = 0; t < max_len; ++t)
    for (int i = 0; i < dim; ++i) {
      const double freq = std::pow(10000.0, -static_cast<double>(i - i % 2) / dim);
      pe(t, i) = static_cast<S>(i % 2 == 0 ? std::sin(t * freq) : std::cos(t * freq));
    }
  return pe;
}

template <typename S>
void positional_encoding_forward(const SeqLayout& layout, Mat<S>& x) {
  CLASP_ASSERT(x.rows() == layout.rows());
  const Mat<S> pe = positional_table<S>(layout.max_len, static_cast<int>(x.cols()));
  for (int b = 0; b < layout.batch; ++b) x.middleRows(b * layout.max_len, layout.max_len) += pe;
}

template Mat<float> positional_table<float>(int, int);
template Mat<double> positional_table<double>(int, int);
template void positional_encoding_forward<float>(const SeqLayout&, Mat<float>&);
template void positional_encoding_forward<double>(const SeqLayout&, Mat<double>&);

}  // namespace clasp::models
