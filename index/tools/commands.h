// The clasp-index subcommands as library functions (the binary is a thin CLI11 main).
//
// Embeddings file format (input of `build`, and of `query`/`eval` query sets): JSON Lines, one
// item per line, UTF-8:
//   {"id": 17, "modality": "text" | "behaviour", "mean": [f32 x dim], "sigma": [f32 x dim],
//    "label": "push red block left", "text": "slide the red cube left", "episode": "train/000017",
//    "target": 42}
// "sigma" may be omitted (a point embedding); "label", "text", "episode" are optional metadata;
// "target" is only read from query sets (the id a strict R@k query should retrieve). Lines that are
// empty or start with '#' are skipped. Errors name the file and line.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "index/index.h"

namespace clasp::index::tools {

struct JsonlRecord {
  Item item;
  uint64_t target = ~0ull;
};

/// Reads an embeddings JSONL file; all items must share one dimension.
std::vector<JsonlRecord> read_jsonl(const std::string& path);

struct BuildOptions {
  std::string input, output, description = "Flat";
  std::string model, data;  // instead of input: encode a dataset with a model (model_build.h)
};
/// Builds an index from an embeddings file (or a model + dataset) and saves a snapshot; returns
/// the item count.
size_t build(const BuildOptions& o, std::ostream& log);

struct QueryOptions {
  std::string index, queries;       // a JSONL query set, or...
  std::vector<uint64_t> ids;        // ...stored items used as queries
  size_t k = 10;
  std::string score = "ip", modality;  // modality: "", "text", "behaviour"
  int ef = 0;
};
/// Prints one JSON line per query: {"query": ..., "hits": [{"id", "score", "label", "text"}]}.
void query(const QueryOptions& o, std::ostream& out);

/// Prints the snapshot's description, generation, dim, item counts per modality and bytes.
void inspect(const std::string& index_path, std::ostream& out);

struct BenchOptions {
  std::string index;
  size_t queries = 200, k = 10, batch = 64;
  std::string score = "ip";
  int ef = 0;
};
/// Latency p50/p99 and batched q/s using stored items as queries; recall@k vs exact for graphs.
void bench(const BenchOptions& o, std::ostream& out);

struct EvalOptions {
  std::string index, queries, score = "ip", modality;
  // Instead of a query file: every stored item of this modality queries the other modality, its
  // strict target being its pair (id ^ 1, the layout of build --model --data).
  std::string stored_queries;
  // With stored_queries: take the query items from this snapshot instead (e.g. the fp32 index of
  // the same items when evaluating its fp16 / int8 copy, so the queries are not quantised too).
  std::string query_index;
  std::vector<size_t> ks{1, 5, 10};
  size_t depth = 100;
  bool diffusion = false;  // also evaluate diffusion re-ranking (Flat indexes)
  double alpha = 0.9;
  size_t knn = 10;
};
/// Strict/semantic R@k and mAP for a query set (optionally with diffusion re-ranking).
void eval(const EvalOptions& o, std::ostream& out);

}  // namespace clasp::index::tools
