// Batch retrieval evaluation over the wire: each query is a text with the semantic label key of
// the behaviour it asks for; a query scores a hit at k when any of its top-k results carries that
// label. Reports R@k and round-trip latency percentiles as measured by the client.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "client/client.h"

namespace clasp::client {

struct EvalQuery {
  std::string text;
  std::string label;  // the wanted behaviour's label key
};

struct EvalResult {
  std::vector<uint32_t> ks;        // ascending
  std::vector<double> recall;      // R@k per ks entry, in [0, 1]
  uint64_t queries = 0;
  uint64_t errors = 0;             // error replies (counted as misses)
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, mean_ms = 0;
  double seconds = 0;
};

/// Runs every query once (k = max(ks)) and scores it. Throws on transport failure.
EvalResult evaluate(Client& client, const std::vector<EvalQuery>& queries, std::vector<uint32_t> ks,
                    const std::string& score = "");
/// Quantile q in [0, 1] of `v` (sorted copy, nearest rank); 0 when empty.
double quantile(std::vector<double> v, double q);
nlohmann::json to_json(const EvalResult& r);
/// A fixed-width table for terminals.
std::string to_table(const EvalResult& r);

}  // namespace clasp::client
