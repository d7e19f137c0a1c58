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

}  // namespace

FlatIndex::FlatIndex(size_t dim, Storage storage) : store_(dim, storage) {}
FlatIndex::FlatIndex(VectorStore store) : store_(std::move(store)) {}

void FlatIndex::validate(const Item& item) const {
  check_item(item, store_.dim());
  check_encodable(store_.storage(), item.mean, "mean", item.id);
  check_encodable(store_.storage(), item.sigma, "sigma", item.id);
}

std::string FlatIndex::description() const {
  return store_.storage() == Storage::kF32 ? "Flat" : std::string("Flat,") + storage_name(store_.storage());
}

size_t FlatIndex::size() const {
  std::shared_lock lock(mu_);
  return store_.size();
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

bool FlatIndex::remove(uint64_t id) {
  std::unique_lock lock(mu_);
  auto r = store_.find(id);
  if (!r) return false;
  store_.swap_remove(*r);
  return true;
}

std::optional<Item> FlatIndex::get(uint64_t id) const {
  std::shared_lock lock(mu_);
  auto r = store_.find(id);
  if (!r) return std::nullopt;
  return store_.item(*r);
}

std::vector<uint64_t> FlatIndex::ids() const {
  std::shared_lock lock(mu_);
  return store_.ids();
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
  const size_t dp = store_.padded_dim();
  std::vector<QueryPlan> plans(b, QueryPlan::make(params.score, dp));
  const bool two = plans[0].with_sigma;  // W2: a second pass over the sigma matrix, summed
  AlignedFloats qm(b * dp), qs(two ? b * dp : 0);
  for (size_t j = 0; j < b; ++j) plans[j].fill(queries[j], dp, qm.data() + j * dp, two ? qs.data() + j * dp : nullptr);

  // Full 32-query tiles go through the micro-kernel; the remainder through the streaming kernel.
  const size_t tiles = b >= kTileQueries ? b / kTileQueries : 0;
  const size_t rest0 = tiles * kTileQueries;
  AlignedFloats qtm(tiles * dp * kTileQueries), qts(two ? tiles * dp * kTileQueries : 0);
  for (size_t t = 0; t < tiles; ++t) {
    kernels::pack_tile32(qm.data() + t * kTileQueries * dp, kTileQueries, dp, dp, qtm.data() + t * dp * kTileQueries);
    if (two)
      kernels::pack_tile32(qs.data() + t * kTileQueries * dp, kTileQueries, dp, dp, qts.data() + t * dp * kTileQueries);
  }

  const int filter = params.modality ? static_cast<int>(*params.modality) : -1;
  const int threads_req = params.threads > 0 ? params.threads : omp_get_max_threads();
  const size_t blocks = (n + kBlockRows - 1) / kBlockRows;
  const int threads = static_cast<int>(std::min<size_t>(threads_req, blocks));
  std::vector<Collector> collectors;
  collectors.reserve(threads);
  for (int t = 0; t < threads; ++t) collectors.emplace_back(b, k_scan);
  const size_t dp_stride = store_.stride();
  const Storage storage = store_.storage();
  const size_t row_bytes = store_.row_bytes();

  // Dots of one query against nr coded rows from r0 (the single-query path: fused decoding).
  auto stream1 = [&](const float* q, const uint8_t* codes, const float* scales, size_t r0, size_t nr, float* out) {
    const uint8_t* rows = codes + r0 * row_bytes;
    switch (storage) {
      case Storage::kF32: kernels::dots_1(q, reinterpret_cast<const float*>(rows), nr, dp_stride, dp, out); break;
      case Storage::kF16: kernels::dots_1_f16(q, reinterpret_cast<const uint16_t*>(rows), nr, dp_stride, dp, out); break;
      case Storage::kI8:
        kernels::dots_1_i8(q, reinterpret_cast<const int8_t*>(rows), scales + r0, nr, dp_stride, dp, out);
        break;
    }
  };

#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    Collector& c = collectors[t];
    // A block's dots: one 32-query tile, the < 32 remaining queries, or the single query at a time.
    AlignedFloats dots(kBlockRows * kTileQueries), dots2(two ? kBlockRows * kTileQueries : 0);
    // Batches over fp16 / int8 rows: each block is decoded once into floats (L2-resident), then
    // every query tile runs the fp32 kernels over it.
    const bool decode = b > 1 && storage != Storage::kF32;
    AlignedFloats dec_m(decode ? kBlockRows * dp : 0), dec_s(decode && two ? kBlockRows * dp : 0);
    auto add2 = [&](size_t count) {
      for (size_t i = 0; i < count; ++i) dots[i] += dots2[i];
    };
#pragma omp for schedule(dynamic, kChunkBlocks) nowait
    for (size_t blk = 0; blk < blocks; ++blk) {
      const size_t r0 = blk * kBlockRows;
      const size_t nr = std::min(kBlockRows, n - r0);
      if (b == 1) {
        stream1(qm.data(), store_.mean_codes(), store_.mean_scales(), r0, nr, dots.data());
        if (two) stream1(qs.data(), store_.sigma_codes(), store_.sigma_scales(), r0, nr, dots2.data()), add2(nr);
        epilogue_1(plans[0], store_, r0, nr, dots.data(), filter, c);
        continue;
      }
      const float* mrows = nullptr;
      const float* srows = nullptr;
      if (decode) {
        store_.decode_means(r0, nr, dec_m.data());
        mrows = dec_m.data();
        if (two) store_.decode_sigmas(r0, nr, dec_s.data()), srows = dec_s.data();
      } else {
        mrows = store_.mean(r0);
        srows = two ? store_.sigma(r0) : nullptr;
      }
      for (size_t tile = 0; tile < tiles; ++tile) {
        kernels::dots_tile32(qtm.data() + tile * dp * kTileQueries, mrows, nr, dp_stride, dp, dots.data());
        if (two)
          kernels::dots_tile32(qts.data() + tile * dp * kTileQueries, srows, nr, dp_stride, dp, dots2.data()),
              add2(nr * kTileQueries);
        epilogue(plans[0], store_, r0, nr, dots.data(), kTileQueries, tile * kTileQueries, kTileQueries,
                 filter, c);
      }
      if (rest0 < b) {
        const size_t nb = b - rest0;
        kernels::dots_multi(qm.data() + rest0 * dp, nb, dp, mrows, nr, dp_stride, dp, dots.data());
        if (two)
          kernels::dots_multi(qs.data() + rest0 * dp, nb, dp, srows, nr, dp_stride, dp, dots2.data()), add2(nr * nb);
        epilogue(plans[0], store_, r0, nr, dots.data(), nb, rest0, nb, filter, c);
      }
    }
  }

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
    for (const auto& e : best) out[j].push_back({store_.id(e.second), plans[j].score_of(e.first)});
  }
  return out;
}

}  // namespace clasp::index
