#include "index/tools/commands.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "common/error.h"
#include "index/diffusion.h"
#include "index/eval.h"
#include "index/factory.h"
#include "index/flat_index.h"
#include "index/index_io.h"
#include "index/tools/model_build.h"

namespace clasp::index::tools {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::vector<float> floats(const json& j, const std::string& where, const char* key) {
  CLASP_CHECK(j.is_array(), where, ": '", key, "' must be an array of numbers");
  std::vector<float> v;
  v.reserve(j.size());
  for (const auto& x : j) {
    CLASP_CHECK(x.is_number(), where, ": '", key, "' holds a non-number");
    v.push_back(x.get<float>());
  }
  return v;
}

SearchParams params_of(const std::string& score, const std::string& modality, int ef) {
  SearchParams p;
  p.score = parse_score(score);
  if (!modality.empty()) p.modality = parse_modality(modality);
  p.ef_search = ef;
  return p;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * v.size()))];
}

}  // namespace

std::vector<JsonlRecord> read_jsonl(const std::string& path) {
  std::ifstream in(path);
  CLASP_CHECK_CODE(in.good(), ErrorCode::kNotFound, path, ": cannot open embeddings file");
  std::vector<JsonlRecord> out;
  std::string line;
  size_t lineno = 0, dim = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(lineno);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception& e) {
      CLASP_CHECK(false, where, ": not JSON: ", e.what());
    }
    CLASP_CHECK(j.is_object() && j.contains("id") && j["id"].is_number_unsigned() && j.contains("mean"), where,
                ": need an object with an unsigned \"id\" and a \"mean\" array");
    JsonlRecord r;
    r.item.id = j["id"].get<uint64_t>();
    r.item.modality = parse_modality(j.value("modality", std::string("behaviour")));
    r.item.mean = floats(j["mean"], where, "mean");
    if (j.contains("sigma")) r.item.sigma = floats(j["sigma"], where, "sigma");
    r.item.meta.label = j.value("label", "");
    r.item.meta.text = j.value("text", "");
    r.item.meta.episode = j.value("episode", "");
    if (j.contains("target")) r.target = j["target"].get<uint64_t>();
    if (dim == 0) dim = r.item.mean.size();
    CLASP_CHECK(dim > 0, where, ": empty mean");
    try {
      check_item(r.item, dim);  // dimension, Inf (JSON has no NaN, but 1e39 overflows float), sigma >= 0
    } catch (const Error& e) {
      throw Error(e.code(), where + ": " + e.what());
    }
    out.push_back(std::move(r));
  }
  CLASP_CHECK(!out.empty(), path, ": no items");
  return out;
}

size_t build(const BuildOptions& o, std::ostream& log) {
  std::vector<Item> items;
  if (!o.model.empty() || !o.data.empty()) {
    CLASP_CHECK(!o.model.empty() && !o.data.empty() && o.input.empty(),
                "build: give either --input FILE, or both --model and --data");
    items = encode_dataset(o.model, o.data, log);
  } else {
    CLASP_CHECK(!o.input.empty(), "build: give --input FILE (or --model and --data)");
    for (auto& r : read_jsonl(o.input)) items.push_back(std::move(r.item));
  }
  auto index = make_index(o.description, items.front().mean.size());
  const auto t0 = Clock::now();
  index->add_batch(items);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  save_index(*index, o.output);
  log << "built " << index->description() << " with " << index->size() << " items of dim " << index->dim() << " in "
      << s << " s -> " << o.output << "\n";
  return index->size();
}

void query(const QueryOptions& o, std::ostream& out) {
  const auto index = load_index(o.index);
  const SearchParams p = params_of(o.score, o.modality, o.ef);
  std::vector<Item> qs;
  if (!o.queries.empty())
    for (auto& r : read_jsonl(o.queries)) qs.push_back(std::move(r.item));
  for (uint64_t id : o.ids) {
    auto it = index->get(id);
    CLASP_CHECK_CODE(it.has_value(), ErrorCode::kNotFound, "no item with id ", id, " in ", o.index);
    qs.push_back(std::move(*it));
  }
  CLASP_CHECK(!qs.empty(), "query: give --queries FILE or --id ID");
  std::vector<GaussianView> qv;
  for (const Item& q : qs) qv.push_back(q.view());
  const auto res = index->search(qv, o.k, p);
  for (size_t j = 0; j < qs.size(); ++j) {
    json hits = json::array();
    for (const Hit& h : res[j]) {
      const auto it = index->get(h.id);
      hits.push_back({{"id", h.id}, {"score", h.score}, {"label", it->meta.label}, {"text", it->meta.text},
                      {"episode", it->meta.episode}, {"modality", modality_name(it->modality)}});
    }
    out << json{{"query", qs[j].id}, {"score", o.score}, {"hits", hits}}.dump() << "\n";
  }
}

void inspect(const std::string& index_path, std::ostream& out) {
  const auto info = inspect_index(index_path);
  const auto index = load_index(index_path);
  size_t text = 0, beh = 0;
  std::set<std::string> labels;
  for (uint64_t id : index->ids()) {
    const auto it = index->get(id);
    (it->modality == Modality::kText ? text : beh)++;
    labels.insert(it->meta.label);
  }
  out << json{{"file", index_path},          {"description", info.description}, {"generation", info.generation},
              {"dim", info.dim},             {"rows", info.items},              {"live_items", index->size()},
              {"text_items", text},          {"behaviour_items", beh},          {"labels", labels.size()},
              {"file_bytes", info.file_bytes}, {"bytes_per_row", info.items ? double(info.file_bytes) / info.items : 0.0}}
             .dump(2)
      << "\n";
}

void bench(const BenchOptions& o, std::ostream& out) {
  const auto index = load_index(o.index);
  const auto ids = index->ids();
  CLASP_CHECK(!ids.empty(), o.index, ": empty index");
  std::vector<Item> qs;
  for (size_t j = 0; j < std::max(o.queries, o.batch); ++j) qs.push_back(*index->get(ids[(j * 7919) % ids.size()]));
  std::vector<GaussianView> qv;
  for (const Item& q : qs) qv.push_back(q.view());
  SearchParams p = params_of(o.score, "", o.ef);
  std::vector<double> lat;
  std::vector<std::vector<Hit>> got;
  for (size_t j = 0; j < o.queries; ++j) {
    const auto t = Clock::now();
    got.push_back(index->search_one(qv[j], o.k, p));
    lat.push_back(std::chrono::duration<double>(Clock::now() - t).count());
  }
  const auto t = Clock::now();
  index->search(std::span(qv.data(), o.batch), o.k, p);
  const double bs = std::chrono::duration<double>(Clock::now() - t).count();
  json r{{"description", index->description()}, {"items", index->size()},  {"dim", index->dim()},
         {"score", o.score},                   {"p50_ms", percentile(lat, 0.5) * 1e3},
         {"p99_ms", percentile(lat, 0.99) * 1e3}, {"batch", o.batch}, {"batch_qps", o.batch / bs}};
  if (index->description() != "Flat") {  // recall against the exact oracle on the same items
    FlatIndex flat(index->dim());
    std::vector<Item> all;
    for (uint64_t id : ids) all.push_back(*index->get(id));
    flat.add_batch(all);
    size_t hit = 0, tot = 0;
    for (size_t j = 0; j < o.queries; ++j) {
      std::set<uint64_t> truth;
      for (const Hit& h : flat.search_one(qv[j], o.k, p)) truth.insert(h.id);
      for (const Hit& h : got[j]) hit += truth.count(h.id);
      tot += truth.size();
    }
    r["recall_at_k"] = double(hit) / tot;
  }
  out << r.dump(2) << "\n";
}

void eval(const EvalOptions& o, std::ostream& out) {
  const auto index = load_index(o.index);
  std::vector<JsonlRecord> recs;
  std::string modality = o.modality;
  if (!o.stored_queries.empty()) {
    CLASP_CHECK(o.queries.empty(), "eval: give --queries or --stored-queries, not both");
    const Modality qm = parse_modality(o.stored_queries);
    std::unique_ptr<Index> other;
    if (!o.query_index.empty()) {
      other = load_index(o.query_index);
      CLASP_CHECK(other->dim() == index->dim(), "eval: --query-index ", o.query_index, " has dimension ",
                  other->dim(), ", the index ", index->dim());
    }
    const Index& source = other ? *other : *index;
    for (uint64_t id : source.ids()) {
      auto it = source.get(id);
      if (it->modality != qm) continue;
      recs.push_back({std::move(*it), id ^ 1ull});
    }
    modality = qm == Modality::kText ? "behaviour" : "text";
  } else {
    CLASP_CHECK(o.query_index.empty(), "eval: --query-index needs --stored-queries");
    recs = read_jsonl(o.queries);
  }
  CLASP_CHECK(!recs.empty(), "eval: no queries");
  std::vector<EvalQuery> qs;
  for (const auto& r : recs) qs.push_back({r.item.view(), r.target, r.item.meta.label});
  const SearchParams p = params_of(o.score, modality, 0);
  auto report = [&](const char* name, const EvalResult& e) {
    json j{{"method", name}, {"queries", e.queries}, {"mAP", e.map}, {"depth", e.depth}};
    for (size_t i = 0; i < e.ks.size(); ++i) {
      j["R@" + std::to_string(e.ks[i]) + "_strict"] = e.recall_strict[i];
      j["R@" + std::to_string(e.ks[i]) + "_semantic"] = e.recall_semantic[i];
    }
    out << j.dump() << "\n";
  };
  report("search", evaluate(*index, qs, o.ks, p, o.depth));
  if (o.diffusion) {
    const auto* flat = dynamic_cast<const FlatIndex*>(index.get());
    CLASP_CHECK_CODE(flat != nullptr, ErrorCode::kUnsupported, "--diffusion needs a Flat index");
    DiffusionParams dp;
    dp.alpha = o.alpha;
    dp.knn = o.knn;
    const DiffusionReranker dr(*flat, dp);
    const Searcher s = [&](const GaussianView& q, size_t k) { return dr.rerank(q, k, p); };
    const auto label = [&](uint64_t id) { return index->get(id)->meta.label; };
    report("diffusion", evaluate(s, label, index->ids(), qs, o.ks, o.depth));
  }
}

}  // namespace clasp::index::tools
