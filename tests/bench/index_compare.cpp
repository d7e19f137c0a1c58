// Side-by-side comparison on the same vectors in one run: clasp Flat / HNSW against FAISS 1.7.3
// (IndexFlatIP, IndexHNSWFlat) and hnswlib 0.6.2, Debian builds. Prints markdown table rows.
//   index_compare --n 100000 --d 256 --data lowrank --exact --hnsw
// Peak figures for the "share" columns are the measured anchors of the project notes on vector search (docs/index.md quotes them)
// (2 cores: 413 GFLOP/s FMA, 55.7 GB/s streaming read).
#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <hnswlib/hnswlib.h>  // defines non-inline functions: this is the only TU including it
#include <immintrin.h>
#include <omp.h>

#include <Eigen/Core>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <set>
#include <thread>

#include "index/factory.h"
#include "index/flat_index.h"
#include "index/hnsw_index.h"
#include "index/kernels.h"
#include "tests/bench/index_data.h"

using namespace clasp::index;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kPeakGflops = 413.0, kPeakGBs = 55.7;

double secs(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Process CPU seconds: on a shared, overloaded machine wall time measures the neighbours too;
// work per CPU-second against the 1-core peak (206.5 GFLOP/s) is the steadier efficiency figure.
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// The 1-minute load average (/proc/loadavg), printed beside long builds.
double load_average() {
  double l = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

struct Lat {
  double p50, p99, mean;
};
Lat percentiles(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double m = 0;
  for (double x : v) m += x;
  return {v[v.size() / 2], v[std::min(v.size() - 1, size_t(v.size() * 0.99))], m / v.size()};
}

double recall(const std::vector<std::vector<int64_t>>& got, const std::vector<std::vector<int64_t>>& truth) {
  size_t hit = 0, tot = 0;
  for (size_t j = 0; j < truth.size(); ++j) {
    std::set<int64_t> t(truth[j].begin(), truth[j].end());
    for (int64_t x : got[j]) hit += t.count(x);
    tot += t.size();
  }
  return double(hit) / tot;
}

std::vector<std::vector<int64_t>> ids_of(const std::vector<std::vector<Hit>>& r) {
  std::vector<std::vector<int64_t>> out;
  for (const auto& h : r) {
    out.emplace_back();
    for (const Hit& x : h) out.back().push_back(int64_t(x.id));
  }
  return out;
}

// The bandwidth floor, measured beside every query: the same bytes streamed by a plain read on
// all threads (one 64-byte load + add per line), optionally with the scan kernels' software
// prefetch. Returns seconds.
double stream_read(const uint8_t* p, size_t bytes, bool prefetch) {
  const auto a = Clock::now();
  int64_t sink = 0;
#pragma omp parallel reduction(+ : sink)
  {
    const size_t t = omp_get_thread_num(), nt = omp_get_num_threads();
    const size_t lines = bytes / 256;
    const uint8_t* lo = p + lines * t / nt * 256;
    const uint8_t* hi = p + lines * (t + 1) / nt * 256;
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (const uint8_t* x = lo; x < hi; x += 256) {
      if (prefetch)
        for (int l = 0; l < 4; ++l) _mm_prefetch(reinterpret_cast<const char*>(x) + 4096 + 64 * l, _MM_HINT_T0);
      a0 = _mm512_add_epi32(a0, _mm512_loadu_si512(x));
      a1 = _mm512_add_epi32(a1, _mm512_loadu_si512(x + 64));
      a2 = _mm512_add_epi32(a2, _mm512_loadu_si512(x + 128));
      a3 = _mm512_add_epi32(a3, _mm512_loadu_si512(x + 192));
    }
    sink += _mm512_reduce_add_epi32(_mm512_add_epi32(_mm512_add_epi32(a0, a1), _mm512_add_epi32(a2, a3)));
  }
  volatile int64_t keep = sink;
  (void)keep;
  return secs(a, Clock::now());
}

// The single-query kernel alone (no top-k, no epilogue) over every row, split like the search.
double kernel_only(const VectorStore& st, const float* q, std::vector<float>& out) {
  const auto a = Clock::now();
  const size_t n = st.size(), dp = st.padded_dim();
#pragma omp parallel
  {
    const size_t t = omp_get_thread_num(), nt = omp_get_num_threads();
    const size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    for (size_t r = lo; r < hi; r += 240) {
      const size_t nr = std::min<size_t>(240, hi - r);
      const uint8_t* rows = st.mean_codes() + r * st.row_bytes();
      switch (st.storage()) {
        case Storage::kF32: kernels::dots_1(q, reinterpret_cast<const float*>(rows), nr, dp, dp, &out[r]); break;
        case Storage::kF16: kernels::dots_1_f16(q, reinterpret_cast<const uint16_t*>(rows), nr, dp, dp, &out[r]); break;
        case Storage::kI8:
          kernels::dots_1_i8(q, reinterpret_cast<const int8_t*>(rows), st.mean_scales() + r, nr, dp, dp, &out[r]);
          break;
      }
    }
  }
  return secs(a, Clock::now());
}

// Fortran BLAS sgemm (libblas.so.3: OpenBLAS here, which FAISS links anyway).
extern "C" void sgemm_(const char* ta, const char* tb, const int* m, const int* n, const int* k, const float* alpha,
                       const float* a, const int* lda, const float* b, const int* ldb, const float* beta, float* c,
                       const int* ldc);

// The GEMM reference for a batch: the same 2*N*d*b FLOP as a batched search, as plain GEMMs of
// 16384-row slices of the means against the b queries (no top-k), by OpenBLAS or Eigen. Measured
// beside the search, it is the rate this machine's BLAS reaches under the same load. Returns seconds.
double gemm_reference(bool blas, const std::vector<float>& means, size_t n, size_t d, const float* q, size_t b) {
  constexpr size_t kSlice = 16384;
  std::vector<float> c(kSlice * b);
  const auto a = Clock::now();
  for (size_t r0 = 0; r0 < n; r0 += kSlice) {
    const int rows = static_cast<int>(std::min(kSlice, n - r0)), m = static_cast<int>(b), k = static_cast<int>(d);
    const float one = 1.0f, zero = 0.0f;
    if (blas) {  // column-major: C(b x rows) = Q^T(b x d) * X^T(d x rows)
      sgemm_("T", "N", &m, &rows, &k, &one, q, &k, &means[r0 * d], &k, &zero, c.data(), &m);
    } else {
      using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      Eigen::Map<const RowMat> x(&means[r0 * d], rows, k), qm(q, m, k);
      Eigen::Map<RowMat> out(c.data(), rows, m);
      out.noalias() = x * qm.transpose();
    }
  }
  volatile float keep = c[0];
  (void)keep;
  return secs(a, Clock::now());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("clasp index vs FAISS / hnswlib");
  size_t n = 100000, d = 256, nq = 200, k = 10;
  std::string data = "lowrank";
  std::vector<size_t> batches{4, 16, 64, 1024};
  std::vector<int> efs{16, 32, 64, 128, 256};
  int M = 16, efc = 200;
  bool exact = false, hnsw = false, faiss_hnsw = false, skip_faiss = false, gemm_ref = false;
  std::string scores = "ip,csd,w2";
  std::vector<std::string> storages{"fp32"};
  app.add_option("--n", n, "items");
  app.add_option("--d", d, "dimension");
  app.add_option("--data", data, "random | lowrank")->check(CLI::IsMember({"random", "lowrank"}));
  app.add_option("--queries", nq, "queries for latency and recall");
  app.add_option("--batches", batches, "batch sizes for throughput");
  app.add_option("--ef", efs, "HNSW efSearch sweep");
  app.add_option("--M", M, "HNSW M");
  app.add_option("--efc", efc, "HNSW efConstruction");
  app.add_option("--scores", scores, "clasp exact scores: ip,csd,w2");
  app.add_option("--storage", storages, "clasp Flat row storages: fp32 fp16 int8");
  app.add_flag("--exact", exact, "exact search: clasp Flat vs FAISS IndexFlatIP");
  app.add_flag("--hnsw", hnsw, "graph search: clasp HNSW vs hnswlib");
  app.add_flag("--faiss-hnsw", faiss_hnsw, "also FAISS IndexHNSWFlat (slow build)");
  app.add_flag("--no-faiss", skip_faiss, "skip FAISS exact");
  app.add_flag("--gemm-ref", gemm_ref, "with --exact: time OpenBLAS and Eigen GEMMs of each batch (>= 64) beside clasp fp32 ip");
  CLI11_PARSE(app, argc, argv);

  std::printf("# n=%zu d=%zu data=%s threads=%d queries=%zu\n", n, d, data.c_str(), omp_get_max_threads(), nq);
  bench::DataGen gen(d, data == "lowrank", 7);
  FlatIndex flat(d);
  std::vector<std::unique_ptr<FlatIndex>> coded;  // the other storages, same items
  for (const std::string& sname : storages)
    if (sname != "fp32") coded.push_back(std::make_unique<FlatIndex>(d, parse_storage(sname)));
  std::vector<float> means(n * d);
  auto t0 = Clock::now();
  for (size_t at = 0; at < n; at += 50000) {
    const auto items = gen.items(std::min<size_t>(50000, n - at), at);
    flat.add_batch(items);
    for (auto& c : coded) c->add_batch(items);
    for (size_t i = 0; i < items.size(); ++i) std::copy(items[i].mean.begin(), items[i].mean.end(), &means[(at + i) * d]);
  }
  std::printf("# data generated + clasp Flat add (%zu storages) in %.1f s\n", 1 + coded.size(), secs(t0, Clock::now()));
  std::printf("# bytes per stored item (d=%zu, metadata excluded): Flat fp32 %zu", d, flat.store().bytes_per_item());
  for (const auto& c : coded) std::printf(", %s %zu", c->description().c_str(), c->store().bytes_per_item());
  std::printf("\n");
  bench::DataGen qgen(d, data == "lowrank", 99);
  const auto qitems = qgen.items(std::max<size_t>(nq, *std::max_element(batches.begin(), batches.end())), 1ull << 40);
  std::vector<GaussianView> qv;
  for (const auto& q : qitems) qv.push_back(q.view());
  std::vector<float> qmeans(qitems.size() * d);
  for (size_t j = 0; j < qitems.size(); ++j) std::copy(qitems[j].mean.begin(), qitems[j].mean.end(), &qmeans[j * d]);
  const std::span<const GaussianView> q_lat(qv.data(), nq);
  const auto truth = ids_of(flat.search(q_lat, k));

  if (exact) {
    std::printf("\n| impl | score | single p50 ms | p99 ms | floor ms (p50 / floor) | GB/s (share of %.1f) | GB per CPU-s | "
                "recall@%zu vs fp32 |", kPeakGBs, k);
    for (size_t b : batches) std::printf(" b%zu q/s (GFLOP/s, share; GFLOP per CPU-s, share of 1-core peak) |", b);
    std::printf("\n|---|---|---|---|---|---|---|---|");
    for (size_t i = 0; i < batches.size(); ++i) std::printf("---|");
    std::printf("\n");
    std::vector<const FlatIndex*> flats{&flat};
    for (const auto& c : coded) flats.push_back(c.get());
    struct Anatomy {
      std::string what;
      double floor_plain, floor_pf, kernel, search, recall;
    };
    std::vector<Anatomy> anatomy;
    for (const FlatIndex* fi : flats) {
      const VectorStore& st = fi->store();
      for (const std::string& sname : {std::string("ip"), std::string("csd"), std::string("w2")}) {
        if (scores.find(sname) == std::string::npos) continue;
        SearchParams p;
        p.score = parse_score(sname);
        const bool two = p.score == Score::kWasserstein2;
        const size_t width = two ? 2 * d : d;
        const size_t bytes = st.size() * st.row_bytes();  // per matrix
        // Single queries, each beside a plain read of the same bytes (and, for ip, the kernel alone
        // and a prefetched read), so the ratio to the floor is measured under the same conditions.
        std::vector<double> lat, fl_plain, fl_pf, kern;
        std::vector<std::vector<int64_t>> got;
        std::vector<float> out(st.size());
        AlignedFloats q(st.padded_dim(), 0.0f);
        const double c0 = cpu_now();
        double cpu_search = 0;
        for (size_t j = 0; j < nq; ++j) {
          fl_plain.push_back(stream_read(st.mean_codes(), bytes, false) +
                             (two ? stream_read(st.sigma_codes(), bytes, false) : 0.0));
          if (p.score == Score::kInnerProduct) {
            fl_pf.push_back(stream_read(st.mean_codes(), bytes, true));
            std::copy(qv[j].mean.begin(), qv[j].mean.end(), q.begin());
            kern.push_back(kernel_only(st, q.data(), out));
          }
          const double cs = cpu_now();
          const auto a = Clock::now();
          const auto hits = fi->search_one(qv[j], k, p);
          lat.push_back(secs(a, Clock::now()));
          cpu_search += cpu_now() - cs;
          got.emplace_back();
          for (const Hit& h : hits) got.back().push_back(int64_t(h.id));
        }
        (void)c0;
        const double cpu1 = cpu_search / nq;
        const Lat L = percentiles(lat);
        const double floor_ms = median(fl_plain) * 1e3;
        const double gbs = double(bytes) * (two ? 2 : 1) / L.mean / 1e9;
        // Recall@k against fp32 exact for the same score (the truth above is ip).
        std::vector<std::vector<int64_t>> ref = ids_of(flat.search(q_lat, k, p));
        const double rec = recall(got, ref);
        std::printf("| clasp %s | %s | %.2f | %.2f | %.2f (%.2fx) | %.1f (%.0f%%) | %.1f | %.4f |", fi->description().c_str(),
                    sname.c_str(), L.p50 * 1e3, L.p99 * 1e3, floor_ms, L.p50 * 1e3 / floor_ms, gbs, 100 * gbs / kPeakGBs,
                    double(bytes) * (two ? 2 : 1) / cpu1 / 1e9, rec);
        if (p.score == Score::kInnerProduct)
          anatomy.push_back({fi->description(), floor_ms, median(fl_pf) * 1e3, median(kern) * 1e3, L.p50 * 1e3, rec});
        for (size_t b : batches) {
          const size_t reps = std::max<size_t>(1, std::min<size_t>(8, 2000000000ull / (n * width * b / 16 + 1)));
          const auto a = Clock::now();
          const double cb = cpu_now();
          for (size_t r = 0; r < reps; ++r) fi->search(std::span(qv.data(), b), k, p);
          const double t = secs(a, Clock::now()) / reps;
          const double ct = (cpu_now() - cb) / reps;
          const double gf = 2.0 * n * width * b / t / 1e9, gfc = 2.0 * n * width * b / ct / 1e9;
          std::printf(" %.0f (%.0f, %.0f%%; %.0f, %.0f%%) |", b / t, gf, 100 * gf / kPeakGflops, gfc,
                      100 * gfc / (kPeakGflops / 2));
        }
        std::printf("\n");
        std::fflush(stdout);
      }
    }
    if (!skip_faiss) {
      faiss::IndexFlatIP fx(d);
      const auto a0 = Clock::now();
      fx.add(n, means.data());
      const double add_s = secs(a0, Clock::now());
      std::vector<float> dist(1024 * k);
      std::vector<faiss::Index::idx_t> lab(1024 * k);
      std::vector<double> lat;
      const size_t nqf = n >= 500000 ? std::min<size_t>(nq, 40) : nq;
      std::vector<std::vector<int64_t>> fids;
      const double c0 = cpu_now();
      for (size_t j = 0; j < nqf; ++j) {
        const auto a = Clock::now();
        fx.search(1, &qmeans[j * d], k, dist.data(), lab.data());
        lat.push_back(secs(a, Clock::now()));
        fids.emplace_back(lab.begin(), lab.begin() + k);
      }
      const double cpu1 = (cpu_now() - c0) / nqf;
      const Lat L = percentiles(lat);
      const double gbs = 4.0 * n * d / L.mean / 1e9;
      std::vector<std::vector<int64_t>> tr(truth.begin(), truth.begin() + nqf);
      std::printf("| FAISS IndexFlatIP | ip | %.2f | %.2f | — | %.1f (%.0f%%) | %.1f | %.4f |", L.p50 * 1e3, L.p99 * 1e3, gbs,
                  100 * gbs / kPeakGBs, 4.0 * n * d / cpu1 / 1e9, recall(fids, tr));
      for (size_t b : batches) {
        const auto a = Clock::now();
        const double cb = cpu_now();
        fx.search(b, qmeans.data(), k, dist.data(), lab.data());
        const double t = secs(a, Clock::now()), ct = cpu_now() - cb;
        const double gf = 2.0 * n * d * b / t / 1e9, gfc = 2.0 * n * d * b / ct / 1e9;
        std::printf(" %.0f (%.0f, %.0f%%; %.0f, %.0f%%) |", b / t, gf, 100 * gf / kPeakGflops, gfc,
                    100 * gfc / (kPeakGflops / 2));
      }
      std::printf("\n# FAISS add %.2f s; FAISS vs clasp top-%zu agreement %.4f\n", add_s, k, recall(fids, tr));
    }
    if (gemm_ref) {
      // Batched search beside plain GEMMs of the same shape, interleaved (best of 2 each), so the
      // efficiency figure is "share of what this machine's BLAS reaches right now".
      std::printf("\n# batched fp32 ip search beside GEMMs of the same FLOP (best of 2, interleaved)\n");
      std::printf("| batch | clasp Flat q/s (GFLOP/s) | OpenBLAS sgemm GFLOP/s | Eigen GEMM GFLOP/s | clasp / OpenBLAS | clasp / Eigen |\n");
      std::printf("|---|---|---|---|---|---|\n");
      for (size_t b : batches) {
        if (b < 64) continue;
        double tc = 1e30, tb = 1e30, te = 1e30;
        for (int rep = 0; rep < 2; ++rep) {
          auto a = Clock::now();
          flat.search(std::span(qv.data(), b), k);
          tc = std::min(tc, secs(a, Clock::now()));
          tb = std::min(tb, gemm_reference(true, means, n, d, qmeans.data(), b));
          te = std::min(te, gemm_reference(false, means, n, d, qmeans.data(), b));
        }
        const double fl = 2.0 * n * d * b / 1e9;
        std::printf("| %zu | %.0f (%.0f) | %.0f | %.0f | %.2f | %.2f |\n", b, b / tc, fl / tc, fl / tb, fl / te, tb / tc,
                    te / tc);
        std::fflush(stdout);
      }
    }
    if (!anatomy.empty()) {
      std::printf("\n# single-query anatomy (ip, medians over %zu queries, %d threads): where the time goes\n", nq,
                  omp_get_max_threads());
      std::printf("| storage | plain read of the bytes ms | prefetched read ms | kernel only ms | search p50 ms | "
                  "search / plain read | search / prefetched read | search / fp32 plain read | recall@%zu vs fp32 |\n",
                  k);
      std::printf("|---|---|---|---|---|---|---|---|---|\n");
      for (const Anatomy& an : anatomy)
        std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.4f |\n", an.what.c_str(), an.floor_plain,
                    an.floor_pf, an.kernel, an.search, an.search / an.floor_plain, an.search / an.floor_pf,
                    an.search / anatomy[0].floor_plain, an.recall);
    }
  }

  if (hnsw) {
    // Both graphs are built first, in alternating chunks of 50k inserts (clasp's, then hnswlib's),
    // so the load of a shared machine falls on both builds alike; wall and CPU seconds are summed
    // per library. Then they are measured side by side: every single query runs on clasp and on
    // hnswlib in turn, and the throughput runs alternate (best of 2).
    HnswParams hp;
    hp.M = M;
    hp.ef_construction = efc;
    HnswIndex ch(d, hp);
    hnswlib::InnerProductSpace space(d);
    hnswlib::HierarchicalNSW<float> hh(&space, n, M, efc, 100);
    const int nt = omp_get_max_threads();
    const double load0 = load_average();
    double c_build = 0, c_cpu = 0, h_build = 0, h_cpu = 0;
    const auto ids = flat.ids();
    for (size_t at = 0; at < n; at += 50000) {
      const size_t end = std::min(n, at + 50000);
      std::vector<Item> chunk;  // the items from the flat store (the same vectors)
      for (size_t i = at; i < end; ++i) chunk.push_back(*flat.get(ids[i]));
      double cpu0 = cpu_now();
      auto t0 = Clock::now();
      ch.add_batch(chunk);
      c_build += secs(t0, Clock::now());
      c_cpu += cpu_now() - cpu0;
      cpu0 = cpu_now();
      t0 = Clock::now();
      if (at == 0) hh.addPoint(means.data(), 0);  // hnswlib's entry point, before its threads
      std::vector<std::thread> th;
      std::atomic<size_t> next{std::max<size_t>(at, 1)};
      for (int t = 0; t < nt; ++t)
        th.emplace_back([&] {
          for (size_t i; (i = next.fetch_add(1)) < end;) hh.addPoint(&means[i * d], i);
        });
      for (auto& t : th) t.join();
      h_build += secs(t0, Clock::now());
      h_cpu += cpu_now() - cpu0;
    }
    const double load1 = load_average();
    const double h_bytes = double(hh.size_data_per_element_ + hh.size_links_per_element_ * 0.06 + sizeof(void*));
    std::printf("# builds in alternating 50k chunks (load %.1f -> %.1f): clasp %.1f s wall, %.1f CPU-s; hnswlib "
                "%.1f s wall, %.1f CPU-s; clasp / hnswlib: wall %.2fx, CPU %.2fx\n",
                load0, load1, c_build, c_cpu, h_build, h_cpu, c_build / h_build, c_cpu / h_cpu);
    std::printf("\n| impl | build s (inserts/s) | build CPU-s | bytes/item | ef | recall@10 | p50 ms (1 thr) | p99 ms | "
                "q/s (%d thr) |\n",
                nt);
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (int ef : efs) {
      SearchParams p;
      p.ef_search = ef;
      p.threads = 1;
      hh.setEf(ef);
      std::vector<double> c_lat, h_lat;
      std::vector<std::vector<int64_t>> c_got, h_got;
      for (size_t j = 0; j < nq; ++j) {
        auto s0 = Clock::now();
        const auto r = ch.search_one(qv[j], k, p);
        c_lat.push_back(secs(s0, Clock::now()));
        c_got.emplace_back();
        for (const Hit& x : r) c_got.back().push_back(int64_t(x.id));
        s0 = Clock::now();
        auto pq = hh.searchKnn(&qmeans[j * d], k);
        h_lat.push_back(secs(s0, Clock::now()));
        h_got.emplace_back();
        while (!pq.empty()) h_got.back().push_back(int64_t(pq.top().second)), pq.pop();
      }
      double c_qps = 0, h_qps = 0;
      for (int rep = 0; rep < 2; ++rep) {
        p.threads = 0;
        auto s0 = Clock::now();
        ch.search(q_lat, k, p);
        c_qps = std::max(c_qps, nq / secs(s0, Clock::now()));
        std::atomic<size_t> nj{0};
        s0 = Clock::now();
        std::vector<std::thread> ts;
        for (int t = 0; t < nt; ++t)
          ts.emplace_back([&] {
            for (size_t j; (j = nj.fetch_add(1)) < nq;) hh.searchKnn(&qmeans[j * d], k);
          });
        for (auto& t : ts) t.join();
        h_qps = std::max(h_qps, nq / secs(s0, Clock::now()));
      }
      const Lat cl = percentiles(c_lat), hl = percentiles(h_lat);
      std::printf("| clasp HNSW%d efC=%d | %.1f (%.0f) | %.1f | %.0f | %d | %.3f | %.3f | %.3f | %.0f |\n", M, efc,
                  c_build, n / c_build, c_cpu, ch.bytes_per_item(), ef, recall(c_got, truth), cl.p50 * 1e3,
                  cl.p99 * 1e3, c_qps);
      std::printf("| hnswlib M=%d efC=%d | %.1f (%.0f) | %.1f | ~%.0f | %d | %.3f | %.3f | %.3f | %.0f |\n", M, efc,
                  h_build, n / h_build, h_cpu, h_bytes, ef, recall(h_got, truth), hl.p50 * 1e3, hl.p99 * 1e3, h_qps);
      std::fflush(stdout);
    }
    if (faiss_hnsw) {
      faiss::IndexHNSWFlat fh(d, M, faiss::METRIC_INNER_PRODUCT);
      fh.hnsw.efConstruction = efc;
      const double cpu0 = cpu_now();
      const auto a = Clock::now();
      fh.add(n, means.data());
      const double build = secs(a, Clock::now()), build_cpu = cpu_now() - cpu0;
      std::vector<float> dist(nq * k);
      std::vector<faiss::Index::idx_t> lab(nq * k);
      for (int ef : efs) {
        fh.hnsw.efSearch = ef;
        std::vector<double> lat;
        std::vector<std::vector<int64_t>> got;
        for (size_t j = 0; j < nq; ++j) {
          const auto s = Clock::now();
          fh.search(1, &qmeans[j * d], k, dist.data(), lab.data());
          lat.push_back(secs(s, Clock::now()));
          got.emplace_back(lab.begin(), lab.begin() + k);
        }
        const auto s = Clock::now();
        fh.search(nq, qmeans.data(), k, dist.data(), lab.data());
        const double qps = nq / secs(s, Clock::now());
        const Lat L = percentiles(lat);
        std::printf("| FAISS IndexHNSWFlat M=%d efC=%d | %.1f (%.0f) | %.1f | — | %d | %.3f | %.3f | %.3f | %.0f |\n", M,
                    efc, build, n / build, build_cpu, ef, recall(got, truth), L.p50 * 1e3, L.p99 * 1e3, qps);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
