// Side-by-side comparison on the same vectors in one run: clasp Flat / HNSW against FAISS 1.7.3
// (IndexFlatIP, IndexHNSWFlat) and hnswlib 0.6.2, Debian builds. Prints markdown table rows.
//   index_compare --n 100000 --d 256 --data lowrank --exact --hnsw
// Peak figures for the "share" columns are the measured anchors of /work/shared/notes/index.md
// (2 cores: 413 GFLOP/s FMA, 55.7 GB/s streaming read).
#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <hnswlib/hnswlib.h>  // defines non-inline functions: this is the only TU including it
#include <omp.h>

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("clasp index vs FAISS / hnswlib");
  size_t n = 100000, d = 256, nq = 200, k = 10;
  std::string data = "lowrank";
  std::vector<size_t> batches{4, 16, 64, 1024};
  std::vector<int> efs{16, 32, 64, 128, 256};
  int M = 16, efc = 200;
  bool exact = false, hnsw = false, faiss_hnsw = false, skip_faiss = false;
  std::string scores = "ip,csd,w2";
  app.add_option("--n", n, "items");
  app.add_option("--d", d, "dimension");
  app.add_option("--data", data, "random | lowrank")->check(CLI::IsMember({"random", "lowrank"}));
  app.add_option("--queries", nq, "queries for latency and recall");
  app.add_option("--batches", batches, "batch sizes for throughput");
  app.add_option("--ef", efs, "HNSW efSearch sweep");
  app.add_option("--M", M, "HNSW M");
  app.add_option("--efc", efc, "HNSW efConstruction");
  app.add_option("--scores", scores, "clasp exact scores: ip,csd,w2");
  app.add_flag("--exact", exact, "exact search: clasp Flat vs FAISS IndexFlatIP");
  app.add_flag("--hnsw", hnsw, "graph search: clasp HNSW vs hnswlib");
  app.add_flag("--faiss-hnsw", faiss_hnsw, "also FAISS IndexHNSWFlat (slow build)");
  app.add_flag("--no-faiss", skip_faiss, "skip FAISS exact");
  CLI11_PARSE(app, argc, argv);

  std::printf("# n=%zu d=%zu data=%s threads=%d queries=%zu\n", n, d, data.c_str(), omp_get_max_threads(), nq);
  bench::DataGen gen(d, data == "lowrank", 7);
  FlatIndex flat(d);
  std::vector<float> means(n * d);
  auto t0 = Clock::now();
  for (size_t at = 0; at < n; at += 50000) {
    const auto items = gen.items(std::min<size_t>(50000, n - at), at);
    flat.add_batch(items);
    for (size_t i = 0; i < items.size(); ++i) std::copy(items[i].mean.begin(), items[i].mean.end(), &means[(at + i) * d]);
  }
  std::printf("# data generated + clasp Flat add in %.1f s; clasp bytes/item %zu (fp32 mean+sigma)\n",
              secs(t0, Clock::now()), flat.store().bytes_per_item());
  bench::DataGen qgen(d, data == "lowrank", 99);
  const auto qitems = qgen.items(std::max<size_t>(nq, *std::max_element(batches.begin(), batches.end())), 1ull << 40);
  std::vector<GaussianView> qv;
  for (const auto& q : qitems) qv.push_back(q.view());
  std::vector<float> qmeans(qitems.size() * d);
  for (size_t j = 0; j < qitems.size(); ++j) std::copy(qitems[j].mean.begin(), qitems[j].mean.end(), &qmeans[j * d]);
  const std::span<const GaussianView> q_lat(qv.data(), nq);
  const auto truth = ids_of(flat.search(q_lat, k));

  if (exact) {
    std::printf("\n| impl | score | single p50 ms | p99 ms | GB/s (share of %.1f) | GB per CPU-s |", kPeakGBs);
    for (size_t b : batches) std::printf(" b%zu q/s (GFLOP/s, share; GFLOP per CPU-s, share of 1-core peak) |", b);
    std::printf("\n|---|---|---|---|---|---|");
    for (size_t i = 0; i < batches.size(); ++i) std::printf("---|");
    std::printf("\n");
    for (const std::string& sname : {std::string("ip"), std::string("csd"), std::string("w2")}) {
      if (scores.find(sname) == std::string::npos) continue;
      SearchParams p;
      p.score = parse_score(sname);
      const size_t width = p.score == Score::kWasserstein2 ? 2 * d : d;
      std::vector<double> lat;
      const double c0 = cpu_now();
      for (size_t j = 0; j < nq; ++j) {
        const auto a = Clock::now();
        flat.search_one(qv[j], k, p);
        lat.push_back(secs(a, Clock::now()));
      }
      const double cpu1 = (cpu_now() - c0) / nq;
      const Lat L = percentiles(lat);
      const double gbs = 4.0 * n * width / L.mean / 1e9;
      std::printf("| clasp Flat | %s | %.2f | %.2f | %.1f (%.0f%%) | %.1f |", sname.c_str(), L.p50 * 1e3, L.p99 * 1e3,
                  gbs, 100 * gbs / kPeakGBs, 4.0 * n * width / cpu1 / 1e9);
      for (size_t b : batches) {
        const size_t reps = std::max<size_t>(1, std::min<size_t>(8, 2000000000ull / (n * width * b / 16 + 1)));
        const auto a = Clock::now();
        const double cb = cpu_now();
        for (size_t r = 0; r < reps; ++r) flat.search(std::span(qv.data(), b), k, p);
        const double t = secs(a, Clock::now()) / reps;
        const double ct = (cpu_now() - cb) / reps;
        const double gf = 2.0 * n * width * b / t / 1e9, gfc = 2.0 * n * width * b / ct / 1e9;
        std::printf(" %.0f (%.0f, %.0f%%; %.0f, %.0f%%) |", b / t, gf, 100 * gf / kPeakGflops, gfc,
                    100 * gfc / (kPeakGflops / 2));
      }
      std::printf("\n");
      std::fflush(stdout);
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
      std::printf("| FAISS IndexFlatIP | ip | %.2f | %.2f | %.1f (%.0f%%) | %.1f |", L.p50 * 1e3, L.p99 * 1e3, gbs,
                  100 * gbs / kPeakGBs, 4.0 * n * d / cpu1 / 1e9);
      for (size_t b : batches) {
        const auto a = Clock::now();
        const double cb = cpu_now();
        fx.search(b, qmeans.data(), k, dist.data(), lab.data());
        const double t = secs(a, Clock::now()), ct = cpu_now() - cb;
        const double gf = 2.0 * n * d * b / t / 1e9, gfc = 2.0 * n * d * b / ct / 1e9;
        std::printf(" %.0f (%.0f, %.0f%%; %.0f, %.0f%%) |", b / t, gf, 100 * gf / kPeakGflops, gfc,
                    100 * gfc / (kPeakGflops / 2));
      }
      std::vector<std::vector<int64_t>> tr(truth.begin(), truth.begin() + nqf);
      std::printf("\n# FAISS add %.2f s; FAISS vs clasp top-%zu agreement %.4f\n", add_s, k, recall(fids, tr));
    }
  }

  if (hnsw) {
    std::printf("\n| impl | build s (inserts/s) | bytes/item | ef | recall@10 | p50 ms (1 thr) | p99 ms | q/s (%d thr) |\n",
                omp_get_max_threads());
    std::printf("|---|---|---|---|---|---|---|---|\n");
    {
      HnswParams hp;
      hp.M = M;
      hp.ef_construction = efc;
      HnswIndex h(d, hp);
      // Rebuild the items from the flat store (the same vectors) in chunks.
      const auto ids = flat.ids();
      double build = 0;
      for (size_t at = 0; at < n; at += 50000) {
        std::vector<Item> chunk;
        for (size_t i = at; i < std::min(n, at + 50000); ++i) chunk.push_back(*flat.get(ids[i]));
        const auto b0 = Clock::now();
        h.add_batch(chunk);
        build += secs(b0, Clock::now());
      }
      for (int ef : efs) {
        SearchParams p;
        p.ef_search = ef;
        p.threads = 1;
        std::vector<double> lat;
        std::vector<std::vector<int64_t>> got;
        for (size_t j = 0; j < nq; ++j) {
          const auto s = Clock::now();
          const auto r = h.search_one(qv[j], k, p);
          lat.push_back(secs(s, Clock::now()));
          got.emplace_back();
          for (const Hit& x : r) got.back().push_back(int64_t(x.id));
        }
        p.threads = 0;
        const auto s = Clock::now();
        h.search(q_lat, k, p);
        const double qps = nq / secs(s, Clock::now());
        const Lat L = percentiles(lat);
        std::printf("| clasp HNSW%d efC=%d | %.1f (%.0f) | %.0f | %d | %.3f | %.3f | %.3f | %.0f |\n", M, efc, build,
                    n / build, h.bytes_per_item(), ef, recall(got, truth), L.p50 * 1e3, L.p99 * 1e3, qps);
        std::fflush(stdout);
      }
    }
    {
      hnswlib::InnerProductSpace space(d);
      hnswlib::HierarchicalNSW<float> h(&space, n, M, efc, 100);
      const auto a = Clock::now();
      h.addPoint(means.data(), 0);
      const int nt = omp_get_max_threads();
      std::vector<std::thread> th;
      std::atomic<size_t> next{1};
      for (int t = 0; t < nt; ++t)
        th.emplace_back([&] {
          for (size_t i; (i = next.fetch_add(1)) < n;) h.addPoint(&means[i * d], i);
        });
      for (auto& t : th) t.join();
      const double build = secs(a, Clock::now());
      const double bytes = double(h.size_data_per_element_ + h.size_links_per_element_ * 0.06 + sizeof(void*));
      for (int ef : efs) {
        h.setEf(ef);
        std::vector<double> lat;
        std::vector<std::vector<int64_t>> got;
        for (size_t j = 0; j < nq; ++j) {
          const auto s = Clock::now();
          auto pq = h.searchKnn(&qmeans[j * d], k);
          lat.push_back(secs(s, Clock::now()));
          got.emplace_back();
          while (!pq.empty()) got.back().push_back(int64_t(pq.top().second)), pq.pop();
        }
        std::atomic<size_t> nj{0};
        const auto s = Clock::now();
        std::vector<std::thread> ts;
        for (int t = 0; t < nt; ++t)
          ts.emplace_back([&] {
            for (size_t j; (j = nj.fetch_add(1)) < nq;) h.searchKnn(&qmeans[j * d], k);
          });
        for (auto& t : ts) t.join();
        const double qps = nq / secs(s, Clock::now());
        const Lat L = percentiles(lat);
        std::printf("| hnswlib M=%d efC=%d | %.1f (%.0f) | ~%.0f | %d | %.3f | %.3f | %.3f | %.0f |\n", M, efc, build,
                    n / build, bytes, ef, recall(got, truth), L.p50 * 1e3, L.p99 * 1e3, qps);
        std::fflush(stdout);
      }
    }
    if (faiss_hnsw) {
      faiss::IndexHNSWFlat fh(d, M, faiss::METRIC_INNER_PRODUCT);
      fh.hnsw.efConstruction = efc;
      const auto a = Clock::now();
      fh.add(n, means.data());
      const double build = secs(a, Clock::now());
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
        std::printf("| FAISS IndexHNSWFlat M=%d efC=%d | %.1f (%.0f) | — | %d | %.3f | %.3f | %.3f | %.0f |\n", M, efc,
                    build, n / build, ef, recall(got, truth), L.p50 * 1e3, L.p99 * 1e3, qps);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
