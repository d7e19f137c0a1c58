#include "experiments/results_spec.h"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/json_config.h"

namespace clasp::experiments {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

Error spec_error(const std::string& what) {
  return Error(ErrorCode::kInvalidArgument, "results spec: " + what);
}

constexpr std::string_view kWhat = "results spec";

void only_keys(const json& j, const std::string& where, const std::vector<std::string_view>& keys) {
  json_config::only_keys(j, kWhat, where, keys);
}

template <typename T>
void get(const json& j, const char* key, T& out) {
  json_config::read(j, kWhat, key, out);
}

template <typename T>
T need(const json& j, const std::string& where, const char* key) {
  if (!j.contains(key)) throw spec_error("'" + where + "' needs '" + key + "'");
  T out{};
  json_config::read(j, kWhat, key, out);
  return out;
}

std::vector<std::string> models_of(const json& row, const std::string& where, bool required) {
  std::vector<std::string> models;
  get(row, "models", models);
  if (required && models.empty()) throw spec_error("'" + where + ".models' must list a model");
  return models;
}

// "root" (relative to the spec's directory), the page's and the results' paths, the datasets.
void load_paths(const json& j, const std::string& file, ResultsSpec& s) {
  const fs::path dir = fs::absolute(fs::path(file)).parent_path();
  fs::path root = (dir / need<std::string>(j, "spec", "root")).lexically_normal();
  if (root.filename().empty() && root.has_parent_path()) root = root.parent_path();  // no trailing '/'
  s.root = root.string();
  get(j, "doc", s.doc);
  get(j, "out", s.out);

  const json& data = j.value("data", json::object());
  only_keys(data, "data", {"unseen", "fresh"});
  s.unseen = need<std::string>(data, "data", "unseen");
  s.fresh = need<std::string>(data, "data", "fresh");
}

void load_table1(const json& j, ResultsSpec& s) {
  const json& t1 = need<json>(j, "spec", "table1");
  only_keys(t1, "table1", {"comment", "gallery", "galleries", "score", "seed", "rows"});
  get(t1, "gallery", s.retrieval.gallery);
  get(t1, "galleries", s.retrieval.galleries);
  get(t1, "seed", s.retrieval.seed);
  s.retrieval.score = models::parse_score(t1.value("score", std::string("ip")));
  if (s.retrieval.galleries < 1) throw spec_error("table1.galleries must be >= 1");
  for (const auto& r : need<json>(t1, "table1", "rows")) {
    only_keys(r, "table1.rows[]", {"name", "chart_label", "paper", "models"});
    ResultsSpec::RetrievalRow row;
    row.name = need<std::string>(r, "table1.rows[]", "name");
    row.chart_label = r.value("chart_label", row.name);
    row.paper = need<std::array<double, 4>>(r, "table1.rows[]", "paper");
    row.models = models_of(r, "table1.rows[" + row.name + "]", true);
    s.table1.push_back(row);
  }
}

void load_table2(const json& j, ResultsSpec& s) {
  const json& t2 = need<json>(j, "spec", "table2");
  only_keys(t2, "table2", {"comment", "beam", "max_length", "rows"});
  get(t2, "beam", s.beam);
  get(t2, "max_length", s.max_length);
  if (s.beam < 1 || s.beam > 64 || s.max_length < 1 || s.max_length > 64)
    throw spec_error("table2.beam and max_length must be in [1, 64]");
  for (const auto& r : need<json>(t2, "table2", "rows")) {
    only_keys(r, "table2.rows[]", {"name", "paper", "decoded", "well_formed_first", "seeds"});
    ResultsSpec::CaptionRow row;
    row.name = need<std::string>(r, "table2.rows[]", "name");
    const std::string where = "table2.rows[" + row.name + "]";
    row.paper = need<double>(r, where, "paper");
    get(r, "decoded", row.decoded);
    if (r.contains("well_formed_first")) row.well_formed_first = need<bool>(r, where, "well_formed_first");
    for (const auto& h : need<json>(r, where, "seeds")) {
      only_keys(h, where + ".seeds[]", {"model", "aux"});
      row.seeds.push_back({need<std::string>(h, where + ".seeds[]", "model"), h.value("aux", std::string())});
    }
    if (row.seeds.empty()) throw spec_error("'" + where + ".seeds' must list a model");
    s.table2.push_back(row);
  }
}

void load_table3(const json& j, ResultsSpec& s) {
  const json& t3 = need<json>(j, "spec", "table3");
  only_keys(t3, "table3", {"comment", "episodes", "horizon", "eval_seeds", "rows"});
  get(t3, "episodes", s.episodes);
  get(t3, "horizon", s.horizon);
  get(t3, "eval_seeds", s.eval_seeds);
  if (s.episodes < 1 || s.horizon < 1 || s.eval_seeds.empty())
    throw spec_error("table3 needs episodes and horizon >= 1 and an evaluation seed");
  for (const auto& r : need<json>(t3, "table3", "rows")) {
    only_keys(r, "table3.rows[]", {"name", "mode", "paper", "models"});
    ResultsSpec::GenerationRow row;
    row.name = need<std::string>(r, "table3.rows[]", "name");
    const std::string where = "table3.rows[" + row.name + "]";
    row.mode = parse_generation_mode(need<std::string>(r, where, "mode"));
    if (r.contains("paper")) row.paper = need<double>(r, where, "paper");
    const bool learned = row.mode == GenerationMode::kText || row.mode == GenerationMode::kPrior;
    row.models = models_of(r, where, learned);
    if (!learned && !row.models.empty()) throw spec_error("'" + where + "': random and demonstrator take no models");
    s.table3.push_back(row);
  }
}

void load_loss_ablations(const json& j, ResultsSpec& s) {
  const json& la = j.value("loss_ablations", json::object());
  only_keys(la, "loss_ablations", {"comment", "rows"});
  for (const auto& r : la.value("rows", json::array())) {
    only_keys(r, "loss_ablations.rows[]", {"name", "betas", "model", "captions", "generation"});
    ResultsSpec::LossAblationRow row;
    row.name = need<std::string>(r, "loss_ablations.rows[]", "name");
    const std::string where = "loss_ablations.rows[" + row.name + "]";
    row.betas = need<std::array<double, 3>>(r, where, "betas");
    row.model = need<std::string>(r, where, "model");
    const json& c = need<json>(r, where, "captions");
    only_keys(c, where + ".captions", {"model", "aux"});
    row.captions = {need<std::string>(c, where + ".captions", "model"), c.value("aux", std::string())};
    row.generation = need<std::string>(r, where, "generation");
    s.loss_ablations.push_back(row);
  }
}

// The contact sheets and the chart, and Table (A)'s tables spec.
void load_sheets_and_ablations(const json& j, ResultsSpec& s) {
  const json& sheets = j.value("sheets", json::object());
  only_keys(sheets, "sheets", {"examples", "captions", "generated", "chart"});
  get(sheets, "examples", s.sheet_examples);
  get(sheets, "captions", s.caption_sheet);
  get(sheets, "generated", s.generation_sheet);
  get(sheets, "chart", s.chart);
  if (s.sheet_examples < 1 || s.sheet_examples > 64) throw spec_error("sheets.examples must be in [1, 64]");

  if (j.contains("ablations")) {
    const json& a = j["ablations"];
    only_keys(a, "ablations", {"spec", "out"});
    s.ablations = need<std::string>(a, "ablations", "spec");
    s.ablations_out = need<std::string>(a, "ablations", "out");
  }
}

}  // namespace

std::string ResultsSpec::path(const std::string& relative) const {
  return (fs::path(root) / relative).lexically_normal().string();
}

ResultsSpec ResultsSpec::load(const std::string& file) {
  const json j = json_config::load_file(file, "results spec");
  only_keys(j, "spec", {"comment", "root", "doc", "out", "data", "table1", "table2", "table3",
                        "loss_ablations", "sheets", "ablations"});
  ResultsSpec s;
  load_paths(j, file, s);
  load_table1(j, s);
  load_table2(j, s);
  load_table3(j, s);
  load_loss_ablations(j, s);
  load_sheets_and_ablations(j, s);
  if (s.table1.empty() || s.table2.empty() || s.table3.empty())
    throw spec_error("table1, table2 and table3 each need a row");
  return s;
}

std::vector<std::string> ResultsSpec::inputs() const {
  std::vector<std::string> in;
  auto add = [&](const std::string& rel) {
    if (!rel.empty() && std::find(in.begin(), in.end(), rel) == in.end()) in.push_back(rel);
  };
  add(unseen + "/episodes.bin");
  add(fresh + "/episodes.bin");
  for (const auto& r : table1)
    for (const auto& m : r.models) add(m);
  for (const auto& r : table2)
    for (const auto& h : r.seeds) {
      add(h.model);
      add(h.aux);
    }
  for (const auto& r : table3)
    for (const auto& m : r.models) add(m);
  for (const auto& r : loss_ablations) {
    add(r.model);
    add(r.captions.model);
    add(r.captions.aux);
    add(r.generation);
  }
  return in;
}

std::vector<std::string> missing_inputs(const ResultsSpec& spec) {
  std::vector<std::string> missing;
  for (const auto& f : spec.inputs())
    if (!fs::exists(spec.path(f))) missing.push_back(f);
  return missing;
}

}  // namespace clasp::experiments
