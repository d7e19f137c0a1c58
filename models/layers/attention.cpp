#include "models/layers/attention.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace clasp::models {

namespace {
constexpr double kParallelWork = 1 << 16;  // multiply-adds below which OpenMP costs more

// Row i of p becomes the softmax of its first `visible` entries; the rest (masked keys) are 0.
template <typename S>
void masked_softmax_row(Mat<S>& p, int i, int visible) {
  const S mx = p.row(i).head(visible).maxCoeff();
  S sum = 0;
  for (int j = 0; j < visible; ++j) sum += (p(i, j) = std::exp(p(i, j) - mx));
  p.row(i).head(visible) /= sum;
  p.row(i).tail(p.cols() - visible).setZero();
}

// Room for `n` cached positions, keeping the cached rows (grown geometrically).
template <typename S>
void reserve_rows(typename MultiHeadAttentionT<S>::KvCache& kv, int n, int dim) {
  if (kv.k.rows() >= n) return;
  const int cap = std::max(n, 2 * static_cast<int>(kv.k.rows()));
  kv.k.conservativeResize(cap, dim);
  kv.v.conservativeResize(cap, dim);
}
}  // namespace

template <typename S>
MultiHeadAttentionT<S>::MultiHeadAttentionT(const std::string& name, int dim, int heads, Rng& rng)
    : qkv_(name + ".qkv", dim, 3 * dim, rng), out_(name + ".out", dim, dim, rng), dim_(dim),
      heads_(heads) {
  CLASP_CHECK(heads > 0 && dim % heads == 0, "attention ", name, ": dim ", dim,
              " is not divisible by heads ", heads);
}

template <typename S>
void MultiHeadAttentionT<S>::forward(const Mat<S>& x, const SeqLayout& layout, bool causal,
                                     Mat<S>& y, Cache& cache) const {
  CLASP_ASSERT(x.rows() == layout.rows() && x.cols() == dim_);
  const int B = layout.batch, T = layout.max_len, H = heads_, dh = dim_ / heads_;
  const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(dh)));
  cache.layout = layout;
  cache.causal = causal;
  qkv_.forward(x, cache.qkv, cache.qkv_cache);
  cache.p.assign(static_cast<size_t>(B * H), Mat<S>());
  Mat<S> att(x.rows(), dim_);
  // One (b, h) pair per iteration: independent, so the split is fixed and results deterministic.
  // Threads only pay off once a pair has real work (tiny batches stay serial).
  const bool parallel = static_cast<double>(B) * H * T * T * dh > kParallelWork;
#pragma omp parallel for schedule(static) if (parallel)
  for (int bh = 0; bh < B * H; ++bh) {
    const int b = bh / H, h = bh % H, len = layout.lengths[static_cast<size_t>(b)];
    const auto q = cache.qkv.block(b * T, h * dh, T, dh);
    const auto k = cache.qkv.block(b * T, dim_ + h * dh, T, dh);
    const auto v = cache.qkv.block(b * T, 2 * dim_ + h * dh, T, dh);
    Mat<S>& p = cache.p[static_cast<size_t>(bh)];
    p.resize(T, T);
    p.noalias() = (q * k.transpose()) * scale;
    for (int i = 0; i < T; ++i) {
      const int last = causal ? std::min(i + 1, len) : len;  // keys [0, last) are visible
      const int visible = std::max(last, 1);
      const S mx = p.row(i).head(visible).maxCoeff();
      S sum = 0;
      for (int j = 0; j < visible; ++j) sum += (p(i, j) = std::exp(p(i, j) - mx));
      p.row(i).head(visible) /= sum;
      p.row(i).tail(T - visible).setZero();
    }
    att.block(b * T, h * dh, T, dh).noalias() = p * v;
  }
  out_.forward(att, y, cache.out_cache);
}

template <typename S>
void MultiHeadAttentionT<S>::forward_append(const Mat<S>& x, KvCache& kv, Mat<S>& y) const {
  CLASP_CHECK(x.cols() == dim_ && x.rows() >= 1, "attention: appending ", x.rows(), "x", x.cols(),
              " to a cache of width ", dim_);
  CLASP_CHECK(kv.len >= 0 && kv.len <= kv.k.rows() && kv.k.rows() == kv.v.rows(), "attention: inconsistent KV cache");
  const int m = static_cast<int>(x.rows()), n = kv.len + m, H = heads_, dh = dim_ / heads_;
  const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(dh)));
  reserve_rows<S>(kv, n, dim_);
  Mat<S> qkv;
  qkv_.apply(x, qkv);
  kv.k.middleRows(kv.len, m) = qkv.middleCols(dim_, dim_);
  kv.v.middleRows(kv.len, m) = qkv.rightCols(dim_);
  Mat<S> att(m, dim_), p(m, n);
  for (int h = 0; h < H; ++h) {
    const auto q = qkv.block(0, h * dh, m, dh);
    const auto k = kv.k.block(0, h * dh, n, dh);
    const auto v = kv.v.block(0, h * dh, n, dh);
    p.noalias() = (q * k.transpose()) * scale;
    // The same softmax as forward(): position len + i sees keys [0, len + i].
    for (int i = 0; i < m; ++i) masked_softmax_row(p, i, kv.len + i + 1);
    att.block(0, h * dh, m, dh).noalias() = p * v;
  }
  kv.len = n;
  out_.apply(att, y);
}

template <typename S>
void MultiHeadAttentionT<S>::forward_append_rows(const Mat<S>& x, const std::vector<KvCache*>& kvs,
                                                 Mat<S>& y) const {
  CLASP_CHECK(x.cols() == dim_ && x.rows() == static_cast<Eigen::Index>(kvs.size()) && !kvs.empty(),
              "attention: appending ", x.rows(), "x", x.cols(), " rows to ", kvs.size(),
              " caches of width ", dim_);
  const int H = heads_, dh = dim_ / heads_;
  const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(dh)));
  Mat<S> qkv;
  qkv_.apply(x, qkv);
  Mat<S> att(x.rows(), dim_), p;
  for (Eigen::Index b = 0; b < x.rows(); ++b) {
    KvCache& kv = *kvs[static_cast<size_t>(b)];
    CLASP_CHECK(kv.len >= 0 && kv.len <= kv.k.rows() && kv.k.rows() == kv.v.rows(),
                "attention: inconsistent KV cache");
    const int n = kv.len + 1;
    reserve_rows<S>(kv, n, dim_);
    kv.k.row(kv.len) = qkv.row(b).segment(dim_, dim_);
    kv.v.row(kv.len) = qkv.row(b).tail(dim_);
    p.resize(1, n);
    for (int h = 0; h < H; ++h) {
      p.noalias() = (qkv.row(b).segment(h * dh, dh) * kv.k.block(0, h * dh, n, dh).transpose()) * scale;
      masked_softmax_row(p, 0, n);
      att.row(b).segment(h * dh, dh).noalias() = p * kv.v.block(0, h * dh, n, dh);
    }
    kv.len = n;
  }
  out_.apply(att, y);
}

template <typename S>
void MultiHeadAttentionT<S>::backward(const Cache& cache, const Mat<S>& dy, Mat<S>& dx) {
  const SeqLayout& layout = cache.layout;
  const int B = layout.batch, T = layout.max_len, H = heads_, dh = dim_ / heads_;
  const S scale = static_cast<S>(1.0 / std::sqrt(static_cast<double>(dh)));
  Mat<S> datt;
  out_.backward(cache.out_cache, dy, datt);
  Mat<S> dqkv(cache.qkv.rows(), cache.qkv.cols());
  const bool parallel = static_cast<double>(B) * H * T * T * dh > kParallelWork;
#pragma omp parallel for schedule(static) if (parallel)
  for (int bh = 0; bh < B * H; ++bh) {
    const int b = bh / H, h = bh % H;
    const auto q = cache.qkv.block(b * T, h * dh, T, dh);
    const auto k = cache.qkv.block(b * T, dim_ + h * dh, T, dh);
    const auto v = cache.qkv.block(b * T, 2 * dim_ + h * dh, T, dh);
    const Mat<S>& p = cache.p[static_cast<size_t>(bh)];
    const Mat<S> dout = datt.block(b * T, h * dh, T, dh);
    Mat<S> dp(T, T);
    dp.noalias() = dout * v.transpose();
    dqkv.block(b * T, 2 * dim_ + h * dh, T, dh).noalias() = p.transpose() * dout;
    // Softmax backward per row: ds = p * (dp - sum_j p_j dp_j); masked entries have p = 0.
    const Eigen::Matrix<S, Eigen::Dynamic, 1> rowdot = p.cwiseProduct(dp).rowwise().sum();
    Mat<S> ds = p.cwiseProduct(dp - rowdot.replicate(1, T)) * scale;
    dqkv.block(b * T, h * dh, T, dh).noalias() = ds * k;
    dqkv.block(b * T, dim_ + h * dh, T, dh).noalias() = ds.transpose() * q;
  }
  qkv_.backward(cache.qkv_cache, dqkv, dx);
}

template class MultiHeadAttentionT<float>;
template class MultiHeadAttentionT<double>;

}  // namespace clasp::models
