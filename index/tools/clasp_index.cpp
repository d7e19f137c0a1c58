// clasp-index: build, query, inspect, bench and eval distribution index files.
//   clasp-index build   --input items.jsonl --output gallery.snap [--type HNSW32]
//   clasp-index build   --model clasp.model --data DIR --output gallery.snap
//   clasp-index query   --index gallery.snap (--queries q.jsonl | --id 17) [--k 10 --score csd]
//   clasp-index inspect --index gallery.snap
//   clasp-index bench   --index gallery.snap [--queries 200 --batch 64 --score w2 --ef 128]
//   clasp-index eval    --index gallery.snap (--queries q.jsonl | --stored-queries text) [--diffusion]
// The embeddings format is documented in index/tools/commands.h.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "common/error.h"
#include "index/tools/commands.h"

using namespace clasp::index::tools;

int main(int argc, char** argv) {
  CLI::App app("clasp-index: Gaussian-embedding index files");
  app.require_subcommand(1);
  BuildOptions b;
  auto* build_cmd = app.add_subcommand("build", "build an index file from an embeddings JSONL file");
  build_cmd->add_option("--input", b.input, "embeddings JSONL");
  build_cmd->add_option("--model", b.model, "model file (with --data): encode a dataset");
  build_cmd->add_option("--data", b.data, "dataset directory (sim episode_io)");
  build_cmd->add_option("--output", b.output, "index snapshot to write")->required();
  build_cmd->add_option("--type", b.description, "factory string: Flat, Flat,fp16, Flat,int8, HNSW32, HNSW16,ef=128,...");
  QueryOptions q;
  auto* query_cmd = app.add_subcommand("query", "top-k for query embeddings or stored items");
  query_cmd->add_option("--index", q.index, "index snapshot")->required();
  query_cmd->add_option("--queries", q.queries, "query JSONL");
  query_cmd->add_option("--id", q.ids, "stored item ids to use as queries");
  query_cmd->add_option("--k", q.k, "results per query");
  query_cmd->add_option("--score", q.score, "ip, cosine, csd, w2 or mc");
  query_cmd->add_option("--modality", q.modality, "only text or behaviour items");
  query_cmd->add_option("--ef", q.ef, "HNSW search beam");
  std::string inspect_path;
  auto* inspect_cmd = app.add_subcommand("inspect", "describe an index file");
  inspect_cmd->add_option("--index", inspect_path, "index snapshot")->required();
  BenchOptions bo;
  auto* bench_cmd = app.add_subcommand("bench", "latency, throughput (and recall for graphs) on stored items");
  bench_cmd->add_option("--index", bo.index, "index snapshot")->required();
  bench_cmd->add_option("--queries", bo.queries, "single queries to time");
  bench_cmd->add_option("--batch", bo.batch, "batch size for throughput");
  bench_cmd->add_option("--k", bo.k, "results per query");
  bench_cmd->add_option("--score", bo.score, "ip, cosine, csd, w2 or mc");
  bench_cmd->add_option("--ef", bo.ef, "HNSW search beam");
  EvalOptions eo;
  auto* eval_cmd = app.add_subcommand("eval", "strict/semantic R@k and mAP for a query set");
  eval_cmd->add_option("--index", eo.index, "index snapshot")->required();
  eval_cmd->add_option("--queries", eo.queries, "query JSONL with target and label");
  eval_cmd->add_option("--stored-queries", eo.stored_queries, "text|behaviour: stored items query the other modality");
  eval_cmd->add_option("--query-index", eo.query_index, "with --stored-queries: take the queries from this snapshot");
  eval_cmd->add_option("--score", eo.score, "ip, cosine, csd, w2 or mc");
  eval_cmd->add_option("--modality", eo.modality, "only text or behaviour items");
  eval_cmd->add_option("--ks", eo.ks, "k values");
  eval_cmd->add_flag("--diffusion", eo.diffusion, "also evaluate diffusion re-ranking");
  eval_cmd->add_option("--alpha", eo.alpha, "diffusion alpha in (0,1)");
  eval_cmd->add_option("--knn", eo.knn, "diffusion graph neighbours");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*build_cmd) build(b, std::cerr);
    if (*query_cmd) query(q, std::cout);
    if (*inspect_cmd) inspect(inspect_path, std::cout);
    if (*bench_cmd) bench(bo, std::cout);
    if (*eval_cmd) eval(eo, std::cout);
  } catch (const clasp::Error& e) {
    spdlog::error("{} ({})", e.what(), clasp::error_code_name(e.code()));
    return 1;
  }
  return 0;
}
