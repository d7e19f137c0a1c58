// `clasp-eval all` (experiments/results_page.h): the page from a tiny spec over tiny trained
// bundles, its cells equal to the evaluations run directly; missing inputs name their command or
// are made by it; bad specs fail clearly; the shipped spec has a rule for every file it reads.
#include <map>
#include <sstream>
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <sstream>

#include "models/heads/heads.h"
#include "experiments/results_chart.h"
#include "experiments/results_page.h"
#include "experiments/ablations.h"
#include "sim/generate.h"
#include "tests/experiments/tiny_tables.h"

namespace clasp::experiments {
using namespace clasp::caption;  // the heads' nets and decoding
using namespace clasp::heads;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::tiny_aux;
using test_support::tiny_clasp;
const auto write = test_support::write_json;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Table (A)'s tiny spec: it trains the bundles the page's rows read.
json tiny_tables() {
  return {{"train", {{"episodes", 10}, {"seed", 3}}},
          {"unseen", {{"episodes", 6}, {"seed", 4}}},
          {"seeds", {1, 2}},
          {"epochs", 1},
          {"aux", tiny_aux()},
          {"runs", {{{"name", "dist"}, {"config", "dist.json"}, {"betas", {1, 1, 1}}}}},
          {"eval", {{"generation_episodes", 2}, {"horizon", 3}, {"galleries", 2}, {"gallery", 4},
                    {"sheet_examples", 2}, {"max_length", 12}}}};
}

// A page over the tiny bundles: root is the test directory.
json tiny_page() {
  const json two = {"a/runs/dist-s1.model", "a/runs/dist-s2.model"};
  return {{"root", "."},
          {"doc", "docs/results.md"},
          {"out", "out"},
          {"data", {{"unseen", "unseen40"}, {"fresh", "a/data/train"}}},
          {"table1", {{"gallery", 10}, {"galleries", 5},
                      {"rows", {{{"name", "shipped"}, {"paper", {73.3, 93.3, 66.7, 100}},
                                 {"models", {std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model"}}},
                                {{"name", "tiny joint"}, {"paper", {73.3, 93.3, 66.7, 100}}, {"models", two}},
                                {{"name", "encoder alone"}, {"paper", {73.3, 93.3, 66.7, 100}},
                                 {"models", {"plain.model"}}}}}}},
          {"table2", {{"beam", 2}, {"max_length", 12},
                      {"rows", {{{"name", "tiny captions"}, {"paper", 46.6},
                                 {"seeds", {{{"model", "a/runs/dist-s1.model"}}}}},
                                {{"name", "tiny decoded"}, {"paper", 26.6}, {"decoded", true},
                                 {"seeds", {{{"model", "a/runs/dist-s1.model"}},
                                            {{"model", "a/runs/dist-s1.model"}, {"aux", "a/runs/dist-s2.model"}}}}}}}}},
          {"table3", {{"episodes", 2}, {"horizon", 3}, {"eval_seeds", {1, 2}},
                      {"rows", {{{"name", "random exploration"}, {"mode", "random"}, {"paper", 27.7}},
                                {{"name", "tiny text"}, {"mode", "text"}, {"paper", 60.0}, {"models", two}},
                                {{"name", "tiny prior"}, {"mode", "prior"}, {"models", two}},
                                {{"name", "demonstrator"}, {"mode", "demonstrator"}}}}}},
          {"loss_ablations",
           {{"rows", {{{"name", "tiny without captions"}, {"betas", {1, 0, 1}}, {"model", "a/runs/dist-s1.model"},
                       {"captions", {{"model", "a/runs/dist-s1.model"}, {"aux", "a/runs/dist-s2.model"}}},
                       {"generation", "a/runs/dist-s2.model"}}}}}},
          {"sheets", {{"examples", 2}, {"captions", "docs/images/c.png"}, {"generated", "docs/images/g.png"},
                      {"chart", "docs/images/chart.png"}}},
          {"ablations", {{"spec", "tables.json"}, {"out", "a"}}}};
}

class ResultsPage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(CLASP_BINARY_DIR) / "results_page_test";
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "docs/images");
    write(dir_ / "dist.json", tiny_clasp("distributional"));
    TablesOptions o;
    o.out_dir = (dir_ / "a").string();
    o.progress = false;
    run_tables(TablesSpec::load(write(dir_ / "tables.json", tiny_tables())), o);
    // Enough unseen episodes that the shipped encoder's four Table I figures differ.
    sim::GenerateConfig gc;
    gc.split = sim::Split::kUnseen;
    gc.episodes = 40;
    gc.seed = 77;
    sim::save_dataset((dir_ / "unseen40").string(), sim::generate_dataset(gc, sim::make_true_state_features));
    // Retrieval reads the encoder alone: a model file without heads is a Table I row too.
    models::ClaspModel::load((dir_ / "a/runs/dist-s1.model").string()).save((dir_ / "plain.model").string());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static ResultsSpec spec(const json& j) { return ResultsSpec::load(write(dir_ / "page.json", j)); }
  static fs::path dir_;
};
fs::path ResultsPage::dir_;

TEST(SeedCell, FormatsSeedsMeanAndSampleSd) {
  EXPECT_EQ(seed_cell({56.0, 56.0, 55.7}), "56.0 / 56.0 / 55.7 (55.9 ± 0.2)");
  EXPECT_EQ(seed_cell({89.71}), "89.7");
  EXPECT_EQ(seed_cell({1.0, 3.0}), "1.0 / 3.0 (2.0 ± 1.4)");
  EXPECT_EQ(seed_cell({}), "");
  // Never rounded onto a bound it does not reach.
  EXPECT_EQ(seed_cell({99.9667}), "99.97");
  EXPECT_EQ(seed_cell({100.0}), "100.0");
  EXPECT_EQ(seed_cell({0.04}), "0.04");
  EXPECT_EQ(seed_cell({0.0}), "0.0");
  EXPECT_EQ(seed_cell({100.0 / 18, 100.0 / 18, 100.0 / 18}), "5.6 / 5.6 / 5.6 (5.6 ± 0.0)");
}

TEST(ResultsChart, DrawsBarsAndRejectsValuesOffTheAxis) {
  const fs::path png = fs::path(CLASP_BINARY_DIR) / "results_chart_test.png";
  fs::remove(png);
  std::vector<ChartPanel> panels = {{"Table", {{"a", {40, 50, 60}, 46.6}, {"b", {27.9}, std::nullopt}}}};
  write_results_chart(panels, "title", png.string());
  EXPECT_TRUE(fs::exists(png));
  fs::remove(png);
  for (double bad : {-1.0, 100.5, std::nan("")}) {
    panels[0].bars[1].seeds = {bad};
    EXPECT_THROW(write_results_chart(panels, "title", png.string()), Error) << bad;
  }
  panels[0].bars[1].seeds = {};
  EXPECT_THROW(write_results_chart(panels, "title", png.string()), Error);
  panels[0].bars[1] = {"b", {1}, 101.0};
  EXPECT_THROW(write_results_chart(panels, "title", png.string()), Error);
  EXPECT_FALSE(fs::exists(png)) << "nothing written for a bad chart";
}

TEST_F(ResultsPage, WritesEveryTableFromTheMeasuredCells) {
  const ResultsSpec s = spec(tiny_page());
  EXPECT_TRUE(missing_inputs(s).empty());
  const json r = run_results(s, {});
  const std::string md = read(dir_ / "docs/results.md");
  for (const char* h : {"## Table I", "## Table II", "## Table III", "by family", "## Contact sheets",
                        "## (A) Ablations", "### (A) Table I", "tiny decoded", "demonstrator",
                        "| tiny without captions | 1.0, 0.0, 1.0 |"})
    EXPECT_NE(md.find(h), std::string::npos) << h;
  for (const char* f : {"out/results.json", "docs/images/c.png", "docs/images/g.png", "docs/images/chart.png"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  EXPECT_NE(md.find("](images/c.png)"), std::string::npos) << "images link relative to the page";

  // Table I's shipped row: its four cells, in order, as the retrieval evaluation gives them.
  const auto shipped = models::ClaspModel::load(std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model");
  const auto rr = models::evaluate_retrieval(
      models::embed_split(shipped, sim::load_dataset((dir_ / "unseen40").string())), s.retrieval);
  const std::vector<double> cells = {rr.text_to_behaviour_strict.r1, rr.text_to_behaviour_strict.r5,
                                     rr.behaviour_to_text_strict.r1, rr.behaviour_to_text_strict.r5};
  ASSERT_NE(cells[0], cells[2]) << "the check below could not tell the directions apart";
  ASSERT_NE(cells[0], cells[1]) << "the check below could not tell R@1 from R@5";
  std::string row = "| shipped |";
  for (double c : cells) row += " " + seed_cell({c}) + " |";
  EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  EXPECT_NE(md.find("| tiny joint | "), std::string::npos);
  ASSERT_FALSE(heads::Heads::bundled((dir_ / "plain.model").string()));
  EXPECT_NE(md.find("| encoder alone | "), std::string::npos);
  // Table II: two seeds for the decoded row, each captioning both sets.
  ASSERT_EQ(r["table2"][1]["per_seed"].size(), 2u);
  EXPECT_EQ(r["table2"][1]["per_seed"][0]["unseen"]["episodes"].get<int>(), 40);
  EXPECT_EQ(r["table2"][1]["per_seed"][0]["fresh"]["episodes"].get<int>(), 10);
  // Table III: [training seed][evaluation seed] for learned rows, evaluation seeds for random.
  ASSERT_EQ(r["table3"][1]["models"].size(), 2u);
  EXPECT_EQ(r["table3"][1]["models"][1].size(), 2u);
  EXPECT_EQ(r["table3"][0]["baseline"].size(), 2u);
  EXPECT_EQ(r["table3"][0]["baseline"][1]["seed"].get<int>(), 2);
  EXPECT_EQ(r["loss_ablations"][0]["text"].size(), 2u);
  EXPECT_EQ(r["loss_ablations"][0]["captions"]["episodes"].get<int>(), 40);
}

TEST_F(ResultsPage, MissingInputsAreListedAndNothingRuns) {
  json j = tiny_page();
  j.erase("ablations");
  j["table1"]["rows"][0]["models"] = {"copy.model"};
  fs::remove(dir_ / "copy.model");
  const auto missing = missing_inputs(spec(j));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0], "copy.model");
  try {
    run_results(spec(j), {});
    ADD_FAILURE() << "ran with a missing model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("copy.model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("experiments/reproduce.sh"), std::string::npos) << e.what();
  }
  // A spec that still carries shell lines is refused: the page runs no commands.
  j["make"] = {{{"file", "copy.model"}, {"command", "cp a/runs/dist-s1.model copy.model"}}};
  EXPECT_THROW(spec(j), Error);
  // Table (A)'s bundles are inputs too: missing, they are trained only when asked.
  j = tiny_page();
  j["ablations"]["out"] = "elsewhere";
  EXPECT_THROW(run_results(spec(j), {}), Error);
  EXPECT_FALSE(fs::exists(dir_ / "elsewhere/runs"));
}

// A model file that is cut short, read late in the run: a clear error, and the page and its
// images stay as the last complete run left them.
TEST_F(ResultsPage, ATruncatedModelFailsTheRunAndLeavesThePageWhole) {
  json j = tiny_page();
  j.erase("ablations");
  ASSERT_NO_THROW(run_results(spec(j), {}));
  const std::string page = read(dir_ / "docs/results.md"), sheet = read(dir_ / "docs/images/g.png");
  const std::string model = read(dir_ / "a/runs/dist-s2.model");
  std::ofstream(dir_ / "cut.model", std::ios::binary) << model.substr(0, model.size() / 2);
  j["table3"]["rows"][2]["models"] = {"a/runs/dist-s1.model", "cut.model"};  // the last learned row
  try {
    run_results(spec(j), {});
    ADD_FAILURE() << "ran on a truncated model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.model"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(dir_ / "docs/results.md"), page);
  EXPECT_EQ(read(dir_ / "docs/images/g.png"), sheet);
  EXPECT_FALSE(fs::exists(dir_ / "docs/results.md.tmp"));
}

TEST_F(ResultsPage, BadSpecsFailClearly) {
  EXPECT_NO_THROW(spec(tiny_page()));
  auto expect_bad = [&](const std::function<void(json&)>& edit, const char* why) {
    json j = tiny_page();
    edit(j);
    EXPECT_THROW(spec(j), Error) << why;
  };
  expect_bad([](json& j) { j["bogus"] = 1; }, "unknown key");
  expect_bad([](json& j) { j.erase("root"); }, "no root");
  expect_bad([](json& j) { j["table1"]["rows"][0]["paper"] = {1, 2}; }, "three paper figures");
  expect_bad([](json& j) { j["table1"]["rows"][0]["models"] = json::array(); }, "no model");
  expect_bad([](json& j) { j["table1"]["rows"][0]["modles"] = 1; }, "misspelt key");
  expect_bad([](json& j) { j["table2"]["beam"] = 0; }, "beam 0");
  expect_bad([](json& j) { j["table2"]["rows"] = json::array(); }, "no Table II row");
  expect_bad([](json& j) { j["table3"]["rows"][0]["mode"] = "dance"; }, "unknown mode");
  expect_bad([](json& j) { j["table3"]["rows"][0]["models"] = {"x.model"}; }, "random with a model");
  expect_bad([](json& j) { j["table3"]["rows"][1].erase("models"); }, "text without a model");
  expect_bad([](json& j) { j["table3"]["eval_seeds"] = json::array(); }, "no evaluation seed");
  expect_bad([](json& j) { j["table1"]["score"] = "cosine"; }, "unknown score");
  expect_bad([](json& j) { j["loss_ablations"]["rows"][0]["betas"] = {1, 0}; }, "two betas");
  expect_bad([](json& j) { j["loss_ablations"]["rows"][0].erase("generation"); }, "no generation model");
  std::ofstream(dir_ / "broken.json") << "{\"root\": ";
  EXPECT_THROW(ResultsSpec::load((dir_ / "broken.json").string()), Error);
  EXPECT_THROW(ResultsSpec::load((dir_ / "nope.json").string()), Error);
}

// The shipped spec: it parses, every file it reads is in the repository or has a rule in
// experiments/reproduce.sh (so that script can rebuild the page from nothing), every rule writes
// a file the spec reads with a script that exists, and its ablation spec loads.
TEST(ShippedResultsSpec, ReproduceHasARuleForEveryInput) {
  const auto s = ResultsSpec::load(std::string(CLASP_SOURCE_DIR) + "/experiments/configs/results.json");
  EXPECT_EQ(fs::path(s.root), fs::path(CLASP_SOURCE_DIR).lexically_normal());
  std::ifstream script(std::string(CLASP_SOURCE_DIR) + "/experiments/reproduce.sh");
  ASSERT_TRUE(script.good());
  std::map<std::string, std::string> rules;  // file -> the script that writes it
  for (std::string line; std::getline(script, line);) {
    std::istringstream words(line);
    std::string need, file, bash, tool;
    if (words >> need >> file >> bash >> tool && need == "need" && bash == "bash") rules[file] = tool;
  }
  const auto inputs = s.inputs();
  for (const auto& f : inputs)
    EXPECT_TRUE(rules.count(f) || fs::exists(s.path(f))) << f << " has no rule in experiments/reproduce.sh";
  for (const auto& [file, tool] : rules) {
    EXPECT_NE(std::find(inputs.begin(), inputs.end(), file), inputs.end()) << file;
    EXPECT_TRUE(tool.rfind("experiments/scripts/", 0) == 0 && fs::exists(s.path(tool))) << tool;
  }
  EXPECT_GT(rules.size(), 10u);
  EXPECT_NO_THROW(TablesSpec::load(s.path(s.ablations)));
  EXPECT_EQ(s.doc, "docs/results.md");
}

}  // namespace
}  // namespace clasp::experiments
