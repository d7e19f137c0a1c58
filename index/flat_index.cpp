#include "index/flat_index.h"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <mutex>

#include "common/error.h"
#include "index/kernels.h"
#include "index/scoring.h"
#include "index/topk.h"

#if defined(__AVX512F__)
#pragma GCC diagnostic ignored "-Wuninitialized"  // GCC 12 inside _mm512 intrinsics, not our code
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#endif

namespace clasp::index {

namespace {

// Rows per block: a block of 240 rows x 256 floats (240 KiB; 480 KiB for W2) stays in the 1 MiB
// L2 while every query tile passes over it. 240 is a multiple of the kernels. 4- and 8-row steps.
constexpr size_t kBlockRows = 240;
constexpr size_t kTileQueries = 32;  // batches of >= 32 use the tiled micro-kernel
// Threads take chunks of blocks dynamically: on a shared machine a thread whose core is busy with
// another process does less of the scan instead of holding up the result. 16 blocks (3840 rows,
// 3.75 MiB of fp32 rows at d = 256) keep each thread's reads long and sequential.
constexpr size_t kChunkBlocks = 16;

// Per-thread scan state: one top-k and a cached threshold per query.
struct Collector {
  std::vector<TopK> heaps;
  std::vector<float> thr;
  Collector(size_t b, size_t k) : heaps(b, TopK(k)), thr(b, -std::numeric_limits<float>::infinity()) {}
  void push(size_t j, float key, uint32_t row) {
    heaps[j].push(key, row);
    thr[j] = heaps[j].threshold();
  }
};

// Turns a block of dots (n rows x b queries, row-major with row pitch `pitch`) into keys and feeds
// the ones that reach each query's threshold into its heap (which breaks ties by row). Rows
// failing the modality filter are skipped. The common case (nothing beats the threshold) is one
// fma + compare per 16 pairs.
void epilogue(const QueryPlan& plan, const VectorStore& s, size_t row0, size_t n, const float* dots,
              size_t pitch, size_t j0, size_t b, int filter, Collector& c) {
  const uint8_t* mod = s.modalities();
  const float* bias = s.biases();
  const float* inv = s.inv_norms();
  for (size_t i = 0; i < n; ++i) {
    const size_t r = row0 + i;
    if (filter >= 0 && mod[r] != filter) continue;
    float scale = 1.0f, add = 0.0f;
    if (plan.key == QueryPlan::Key::kInvNorm) scale = inv[r];
    if (plan.key == QueryPlan::Key::kBiased) scale = 2.0f, add = bias[r];
    const float* d = dots + i * pitch;
    size_t j = 0;
#if defined(__AVX512F__)
    const __m512 vs = _mm512_set1_ps(scale), va = _mm512_set1_ps(add);
    for (; j + 16 <= b; j += 16) {
      const __m512 key = _mm512_fmadd_ps(_mm512_loadu_ps(d + j), vs, va);
      __mmask16 m = _mm512_cmp_ps_mask(key, _mm512_loadu_ps(c.thr.data() + j0 + j), _CMP_GE_OQ);
      while (m) {
        const int l = __builtin_ctz(m);
        m &= m - 1;
        const float kv = d[j + l] * scale + add;
        if (kv >= c.thr[j0 + j + l]) c.push(j0 + j + l, kv, static_cast<uint32_t>(r));
      }
    }
#endif
    for (; j < b; ++j) {
      const float kv = d[j] * scale + add;
      if (kv >= c.thr[j0 + j]) c.push(j0 + j, kv, static_cast<uint32_t>(r));
    }
  }
}

// The single-query epilogue, 16 rows per step: keys, the threshold test and the modality filter
// are vector masks, so a row that loses (almost all of them) costs a fraction of an instruction.
void epilogue_1(const QueryPlan& plan, const VectorStore& s, size_t row0, size_t n, const float* dots, int filter,
                Collector& c) {
  size_t i = 0;
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__)
  const uint8_t* mod = s.modalities() + row0;
  const float* bias = s.biases() + row0;
  const float* inv = s.inv_norms() + row0;
  alignas(64) float keys[16];
  for (; i + 16 <= n; i += 16) {
    __m512 key = _mm512_loadu_ps(dots + i);
    if (plan.key == QueryPlan::Key::kInvNorm) key = _mm512_mul_ps(key, _mm512_loadu_ps(inv + i));
    if (plan.key == QueryPlan::Key::kBiased) key = _mm512_fmadd_ps(key, _mm512_set1_ps(2.0f), _mm512_loadu_ps(bias + i));
    __mmask16 m = _mm512_cmp_ps_mask(key, _mm512_set1_ps(c.thr[0]), _CMP_GE_OQ);
    if (filter >= 0)
      m &= _mm_cmpeq_epi8_mask(_mm_loadu_si128(reinterpret_cast<const __m128i*>(mod + i)),
                               _mm_set1_epi8(static_cast<char>(filter)));
    if (!m) continue;
    _mm512_store_ps(keys, key);
    while (m) {
      const int l = __builtin_ctz(m);
      m &= m - 1;
      if (keys[l] >= c.thr[0]) c.push(0, keys[l], static_cast<uint32_t>(row0 + i + l));
    }
  }
#endif
  if (i < n) epilogue(plan, s, row0 + i, n - i, dots + i, 1, 0, 1, filter, c);
}

// A batch of queries laid out for the kernels: one row of padded_dim floats per query (and of
// its sigma for W2), and the full 32-query tiles packed for the micro-kernel; the queries from
// rest0 on go through the streaming kernel.
struct ScanQueries {
  size_t b = 0, dp = 0;
  std::vector<QueryPlan> plans;
  bool two = false;  // W2: a second pass over the sigma matrix, summed
  AlignedFloats qm, qs;
  size_t tiles = 0, rest0 = 0;
  AlignedFloats qtm, qts;
};

ScanQueries prepare_queries(std::span<const GaussianView> queries, Score score, size_t dp) {
  ScanQueries q;
  const size_t b = queries.size();
  q.b = b;
  q.dp = dp;
  q.plans.assign(b, QueryPlan::make(score, dp));
  q.two = q.plans[0].with_sigma;
  q.qm.resize(b * dp);
  q.qs.resize(q.two ? b * dp : 0);
  for (size_t j = 0; j < b; ++j)
    q.plans[j].fill(queries[j], dp, q.qm.data() + j * dp, q.two ? q.qs.data() + j * dp : nullptr);
  q.tiles = b >= kTileQueries ? b / kTileQueries : 0;
  q.rest0 = q.tiles * kTileQueries;
  q.qtm.resize(q.tiles * dp * kTileQueries);
  q.qts.resize(q.two ? q.tiles * dp * kTileQueries : 0);
  for (size_t t = 0; t < q.tiles; ++t) {
    kernels::pack_tile32(q.qm.data() + t * kTileQueries * dp, kTileQueries, dp, dp, q.qtm.data() + t * dp * kTileQueries);
    if (q.two)
      kernels::pack_tile32(q.qs.data() + t * kTileQueries * dp, kTileQueries, dp, dp, q.qts.data() + t * dp * kTileQueries);
  }
  return q;
}

// Dots of one query against nr coded rows from r0 (the single-query path: fused decoding).
void stream_dots_1(const VectorStore& s, const float* q, const uint8_t* codes, const float* scales, size_t r0,
                   size_t nr, float* out) {
  const uint8_t* rows = codes + r0 * s.row_bytes();
  const size_t stride = s.stride(), dp = s.padded_dim();
  switch (s.storage()) {
    case Storage::kF32: kernels::dots_1(q, reinterpret_cast<const float*>(rows), nr, stride, dp, out); break;
    case Storage::kF16: kernels::dots_1_f16(q, reinterpret_cast<const uint16_t*>(rows), nr, stride, dp, out); break;
    case Storage::kI8:
      kernels::dots_1_i8(q, reinterpret_cast<const int8_t*>(rows), scales + r0, nr, stride, dp, out);
      break;
  }
}

// One thread's buffers: a block's dots (one 32-query tile, the < 32 remaining queries, or the
// single query) and, for batches over fp16 / int8 rows, the block decoded once into floats
// (L2-resident) for every query tile to run the fp32 kernels over.
struct ScanScratch {
  AlignedFloats dots, dots2, dec_m, dec_s;
  bool decode;
  ScanScratch(const VectorStore& s, const ScanQueries& q)
      : dots(kBlockRows * kTileQueries), dots2(q.two ? kBlockRows * kTileQueries : 0),
        dec_m(q.b > 1 && s.storage() != Storage::kF32 ? kBlockRows * q.dp : 0),
        dec_s(q.b > 1 && s.storage() != Storage::kF32 && q.two ? kBlockRows * q.dp : 0),
        decode(q.b > 1 && s.storage() != Storage::kF32) {}
  void add2(size_t count) {
    for (size_t i = 0; i < count; ++i) dots[i] += dots2[i];
  }
};

// Rows [r0, r0 + nr) against every query, into the collector.
void scan_block(const VectorStore& s, const ScanQueries& q, size_t r0, size_t nr, int filter, ScanScratch& w,
                Collector& c) {
  const size_t dp = q.dp, stride = s.stride();
  if (q.b == 1) {
    stream_dots_1(s, q.qm.data(), s.mean_codes(), s.mean_scales(), r0, nr, w.dots.data());
    if (q.two) stream_dots_1(s, q.qs.data(), s.sigma_codes(), s.sigma_scales(), r0, nr, w.dots2.data()), w.add2(nr);
    epilogue_1(q.plans[0], s, r0, nr, w.dots.data(), filter, c);
    return;
  }
  const float* mrows = nullptr;
  const float* srows = nullptr;
  if (w.decode) {
    s.decode_means(r0, nr, w.dec_m.data());
    mrows = w.dec_m.data();
    if (q.two) s.decode_sigmas(r0, nr, w.dec_s.data()), srows = w.dec_s.data();
  } else {
    mrows = s.mean(r0);
    srows = q.two ? s.sigma(r0) : nullptr;
  }
  for (size_t tile = 0; tile < q.tiles; ++tile) {
    kernels::dots_tile32(q.qtm.data() + tile * dp * kTileQueries, mrows, nr, stride, dp, w.dots.data());
    if (q.two)
      kernels::dots_tile32(q.qts.data() + tile * dp * kTileQueries, srows, nr, stride, dp, w.dots2.data()),
          w.add2(nr * kTileQueries);
    epilogue(q.plans[0], s, r0, nr, w.dots.data(), kTileQueries, tile * kTileQueries, kTileQueries, filter, c);
  }
  if (q.rest0 < q.b) {
    const size_t nb = q.b - q.rest0;
    kernels::dots_multi(q.qm.data() + q.rest0 * dp, nb, dp, mrows, nr, stride, dp, w.dots.data());
    if (q.two)
      kernels::dots_multi(q.qs.data() + q.rest0 * dp, nb, dp, srows, nr, stride, dp, w.dots2.data()), w.add2(nr * nb);
    epilogue(q.plans[0], s, r0, nr, w.dots.data(), nb, q.rest0, nb, filter, c);
  }
}

// The blocked scan over every row, split over threads: one collector per thread, to be merged.
std::vector<Collector> scan(const VectorStore& s, const ScanQueries& q, size_t k_scan, const SearchParams& params) {
  const size_t n = s.size();
  const int filter = params.modality ? static_cast<int>(*params.modality) : -1;
  const int threads_req = params.threads > 0 ? params.threads : omp_get_max_threads();
  const size_t blocks = (n + kBlockRows - 1) / kBlockRows;
  const int threads = static_cast<int>(std::min<size_t>(threads_req, blocks));
  std::vector<Collector> collectors;
  collectors.reserve(threads);
  for (int t = 0; t < threads; ++t) collectors.emplace_back(q.b, k_scan);
#pragma omp parallel num_threads(threads)
  {
    Collector& c = collectors[omp_get_thread_num()];
    ScanScratch w(s, q);
#pragma omp for schedule(dynamic, kChunkBlocks) nowait
    for (size_t blk = 0; blk < blocks; ++blk) {
      const size_t r0 = blk * kBlockRows;
      scan_block(s, q, r0, std::min(kBlockRows, n - r0), filter, w, c);
    }
  }
  return collectors;
}

}  // namespace

FlatIndex::FlatIndex(size_t dim, Storage storage)
    : StoreIndex(VectorStore(dim, storage), VectorStore::Removal::kSwapLast) {}
FlatIndex::FlatIndex(VectorStore store) : StoreIndex(std::move(store), VectorStore::Removal::kSwapLast) {}

void FlatIndex::validate(const Item& item) const {
  check_item(item, store_.dim());
  check_encodable(store_.storage(), item.mean, "mean", item.id);
  check_encodable(store_.storage(), item.sigma, "sigma", item.id);
}

std::string FlatIndex::description() const {
  return store_.storage() == Storage::kF32 ? "Flat" : std::string("Flat,") + storage_name(store_.storage());
}

void FlatIndex::add(const Item& item) {
  validate(item);
  std::unique_lock lock(mu_);
  store_.append(item);
}

void FlatIndex::add_batch(std::span<const Item> items) {
  for (const Item& it : items) validate(it);
  std::unique_lock lock(mu_);
  check_batch_ids(items, [&](uint64_t id) { return store_.find(id).has_value(); });
  store_.reserve(store_.size() + items.size());
  for (const Item& it : items) store_.append(it);
}

std::vector<std::vector<Hit>> FlatIndex::search(std::span<const GaussianView> queries, size_t k,
                                                const SearchParams& params) const {
  check_queries(queries, store_.dim(), k, params);
  std::shared_lock lock(mu_);
  return search_locked(queries, k, params);
}

std::vector<std::vector<Hit>> FlatIndex::search_locked(std::span<const GaussianView> queries, size_t k,
                                                       const SearchParams& params) const {
  const size_t b = queries.size();
  const size_t n = store_.size();
  std::vector<std::vector<Hit>> out(b);
  if (b == 0 || n == 0) return out;

  const bool mc = params.score == Score::kMatchProb;
  const size_t k_scan = mc ? (params.mc_candidates == 0 ? n : std::max<size_t>(k, params.mc_candidates)) : k;
  const ScanQueries q = prepare_queries(queries, params.score, store_.padded_dim());
  const std::vector<Collector> collectors = scan(store_, q, k_scan, params);
  for (size_t j = 0; j < b; ++j) {
    TopK merged(k_scan);
    for (const Collector& c : collectors) merged.merge(c.heaps[j]);
    const auto best = merged.sorted();
    if (mc) {
      std::vector<uint32_t> rows;
      rows.reserve(best.size());
      for (const auto& e : best) rows.push_back(e.second);
      out[j] = rescore_match_prob(store_, queries[j], rows, k, params.mc);
      continue;
    }
    out[j].reserve(best.size());
    for (const auto& e : best) out[j].push_back({store_.id(e.second), q.plans[j].score_of(e.first)});
  }
  return out;
}

}  // namespace clasp::index
