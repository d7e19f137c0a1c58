#include "index/tools/commands.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "tests/index/temp_dir.h"
#include "tests/index/test_data.h"

namespace clasp::index::tools {
namespace {

using nlohmann::json;

void write_jsonl(const std::string& path, const std::vector<Item>& items, bool targets = false) {
  std::ofstream f(path);
  f << "# comment lines are skipped\n";
  for (const Item& it : items) {
    json j{{"id", it.id}, {"modality", modality_name(it.modality)}, {"mean", it.mean}, {"sigma", it.sigma},
           {"label", it.meta.label}, {"text", "t" + std::to_string(it.id)}};
    if (targets) j["target"] = it.id - 1000;
    f << j.dump() << "\n";
  }
}

TEST(Commands, BuildInspectQueryBenchEval) {
  testing::TempDir dir;
  const auto items = testing::make_items(300, 16, 3, 4);
  write_jsonl(dir.file("items.jsonl"), items);
  for (const char* type : {"Flat", "HNSW8,ef=64"}) {
    std::ostringstream log;
    const std::string snap = dir.file(std::string(type).substr(0, 4) + ".snap");
    EXPECT_EQ(build({dir.file("items.jsonl"), snap, type, "", ""}, log), 300u);
    std::ostringstream ins;
    inspect(snap, ins);
    const auto info = json::parse(ins.str());
    EXPECT_EQ(info["live_items"], 300);
    EXPECT_EQ(info["dim"], 16);
    EXPECT_EQ(info["text_items"], 150);
    std::ostringstream qout;
    QueryOptions qo;
    qo.index = snap;
    qo.ids = {5, 6};
    qo.k = 3;
    qo.score = "w2";
    qo.ef = 300;  // ef >= N: the graph search reaches every item, so the self-match is exact
    query(qo, qout);
    std::istringstream lines(qout.str());
    std::string line;
    std::getline(lines, line);
    const auto r = json::parse(line);
    EXPECT_EQ(r["query"], 5);
    ASSERT_EQ(r["hits"].size(), 3u);
    EXPECT_EQ(r["hits"][0]["id"], 5);  // an item is its own nearest W2 neighbour
    EXPECT_EQ(r["hits"][0]["text"], "t5");
    std::ostringstream bout;
    BenchOptions bo;
    bo.index = snap;
    bo.queries = 20;
    bo.batch = 8;
    bench(bo, bout);
    const auto b = json::parse(bout.str());
    EXPECT_GT(b["batch_qps"].get<double>(), 0.0);
    if (std::string(type) != "Flat") {
      EXPECT_GE(b["recall_at_k"].get<double>(), 0.9);
    }
  }
  // Queries: perturbed copies whose target is the original (ids offset by 1000).
  auto qs = std::vector<Item>(items.begin(), items.begin() + 30);
  for (auto& q : qs) {
    q.id += 1000;
    q.mean[0] += 0.01f;
  }
  write_jsonl(dir.file("q.jsonl"), qs, true);
  std::ostringstream eout;
  EvalOptions eo;
  eo.index = dir.file("Flat.snap");
  eo.queries = dir.file("q.jsonl");
  eo.diffusion = true;
  eval(eo, eout);
  std::istringstream el(eout.str());
  std::string l1, l2;
  std::getline(el, l1);
  std::getline(el, l2);
  const auto e1 = json::parse(l1), e2 = json::parse(l2);
  EXPECT_EQ(e1["method"], "search");
  EXPECT_DOUBLE_EQ(e1["R@1_strict"].get<double>(), 1.0);
  EXPECT_EQ(e2["method"], "diffusion");
  EXPECT_GE(e2["R@10_semantic"].get<double>(), 0.0);
  // Stored text items query the behaviour items (pairs id ^ 1).
  EvalOptions so;
  so.index = dir.file("Flat.snap");
  so.stored_queries = "text";
  std::ostringstream sout;
  eval(so, sout);
  const auto s1 = json::parse(sout.str());
  EXPECT_EQ(s1["queries"], 150);
  EXPECT_GE(s1["R@10_strict"].get<double>(), 0.0);
  // The same queries taken from another snapshot of the same items (an int8 copy is evaluated
  // with the fp32 queries): same query count, and against itself the same result.
  EvalOptions qo = so;
  qo.query_index = so.index;
  std::ostringstream qout;
  eval(qo, qout);
  EXPECT_EQ(json::parse(qout.str()), s1);
  qo.stored_queries.clear();
  qo.queries = dir.file("q.jsonl");
  EXPECT_THROW(eval(qo, qout), Error);  // --query-index without --stored-queries
  so.queries = dir.file("q.jsonl");
  EXPECT_THROW(eval(so, sout), Error);
}

TEST(Commands, BadEmbeddingFilesNameTheLine) {
  testing::TempDir dir;
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    std::ofstream(dir.file("bad.jsonl")) << text;
    try {
      read_jsonl(dir.file("bad.jsonl"));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("{\"id\": 1, \"mean\": [1, 2]}\n{\"id\": 2, \"mean\": [1, 2, 3]}\n", "bad.jsonl:2");
  expect_error("{\"id\": 1, \"mean\": [1, 2]\n", "bad.jsonl:1");
  expect_error("{\"id\": -1, \"mean\": [1]}\n", "bad.jsonl:1");
  expect_error("{\"id\": 1, \"mean\": [1, \"x\"]}\n", "non-number");
  expect_error("{\"id\": 1, \"mean\": [1, 2], \"sigma\": [0.1, -1]}\n", "sigma");
  expect_error("{\"id\": 1, \"mean\": [1e39]}\n", "not finite");
  expect_error("", "no items");
  EXPECT_THROW(read_jsonl(dir.file("missing.jsonl")), Error);
}

}  // namespace
}  // namespace clasp::index::tools
