#include "client/eval.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace clasp::client {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

EvalResult evaluate(Client& client, const std::vector<EvalQuery>& queries, std::vector<uint32_t> ks,
                    const std::string& score) {
  CLASP_CHECK(!ks.empty(), "evaluate: no k given");
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  CLASP_CHECK(ks.front() >= 1, "evaluate: k must be >= 1");
  EvalResult r;
  r.ks = ks;
  std::vector<uint64_t> hits(ks.size(), 0);
  std::vector<double> ms;
  ms.reserve(queries.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& q : queries) {
    api::RetrieveRequest req;
    req.kind = api::QueryKind::kText;
    req.text = q.text;
    req.k = ks.back();
    req.score = score;
    const auto s = std::chrono::steady_clock::now();
    const api::RetrieveReply rep = client.retrieve(req);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count());
    ++r.queries;
    if (!rep.info.ok()) {
      ++r.errors;
      continue;
    }
    // Rank of the first hit with the wanted label (SIZE_MAX if none).
    size_t first = SIZE_MAX;
    for (size_t i = 0; i < rep.hits.size(); ++i)
      if (rep.hits[i].label == q.label) {
        first = i;
        break;
      }
    for (size_t j = 0; j < ks.size(); ++j)
      if (first < ks[j]) ++hits[j];
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t j = 0; j < ks.size(); ++j)
    r.recall.push_back(r.queries ? static_cast<double>(hits[j]) / static_cast<double>(r.queries) : 0.0);
  r.p50_ms = quantile(ms, 0.5);
  r.p90_ms = quantile(ms, 0.9);
  r.p99_ms = quantile(ms, 0.99);
  double sum = 0;
  for (double x : ms) sum += x;
  r.mean_ms = ms.empty() ? 0 : sum / static_cast<double>(ms.size());
  return r;
}

nlohmann::json to_json(const EvalResult& r) {
  nlohmann::json recall = nlohmann::json::object();
  for (size_t j = 0; j < r.ks.size(); ++j) recall["R@" + std::to_string(r.ks[j])] = r.recall[j];
  return {{"queries", r.queries}, {"errors", r.errors}, {"recall", recall},
          {"latency_ms", {{"p50", r.p50_ms}, {"p90", r.p90_ms}, {"p99", r.p99_ms}, {"mean", r.mean_ms}}},
          {"seconds", r.seconds}};
}

std::string to_table(const EvalResult& r) {
  std::string out;
  char line[128];
  std::snprintf(line, sizeof line, "%-10s %10s\n", "metric", "value");
  out += line;
  for (size_t j = 0; j < r.ks.size(); ++j) {
    std::snprintf(line, sizeof line, "%-10s %10.4f\n", ("R@" + std::to_string(r.ks[j])).c_str(), r.recall[j]);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-10s %10.3f\n%-10s %10.3f\n%-10s %10.3f\n%-10s %10llu\n%-10s %10llu\n", "p50 ms",
                r.p50_ms, "p90 ms", r.p90_ms, "p99 ms", r.p99_ms, "queries", static_cast<unsigned long long>(r.queries),
                "errors", static_cast<unsigned long long>(r.errors));
  out += line;
  return out;
}

}  // namespace clasp::client
