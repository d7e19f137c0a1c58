// `clasp-eval ablations` end to end on a tiny spec (tiny data, one seed, one epoch, tiny models):
// every table is produced from measured per-seed records, the contact sheets are written, a
// second run reuses the bundles instead of retraining; bad specs fail with clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "models/heads/heads.h"
#include "experiments/ablations.h"
#include "models/config.h"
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

json tiny_spec() {
  return {{"train", {{"episodes", 10}, {"seed", 3}}},
          {"unseen", {{"episodes", 6}, {"seed", 4}}},
          {"seeds", {1}},
          {"epochs", 1},
          {"aux", tiny_aux()},
          {"runs",
           {{{"name", "distributional"}, {"config", "dist.json"}, {"betas", {1, 1, 1}}},
            {{"name", "seq2seq"}, {"config", "det.json"}, {"betas", {0, 1, 0}}}}},
          {"eval", {{"generation_episodes", 3}, {"horizon", 5}, {"galleries", 2}, {"gallery", 4},
                    {"sheet_examples", 2}, {"max_length", 12}}}};
}

TEST(Tables, TinySpecEndToEnd) {
  const fs::path dir = fs::path(CLASP_BINARY_DIR) / "tables_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "dist.json", tiny_clasp("distributional"));
  write(dir / "det.json", tiny_clasp("deterministic"));
  const auto spec = TablesSpec::load(write(dir / "spec.json", tiny_spec()));
  TablesOptions o;
  o.out_dir = (dir / "out").string();
  o.progress = false;
  const json r = run_tables(spec, o);
  ASSERT_EQ(r["runs"].size(), 2u);
  for (const auto& run : r["runs"]) {
    ASSERT_EQ(run["per_seed"].size(), 1u);
    const auto& rec = run["per_seed"][0];
    EXPECT_TRUE(rec["trained"].get<bool>());
    EXPECT_EQ(rec["caption"]["episodes"].get<int>(), 6);
    EXPECT_EQ(rec["text"]["episodes"].get<int>(), 3);
    EXPECT_GE(rec["retrieval"]["text_r5"].get<double>(), rec["retrieval"]["text_r1"].get<double>());
  }
  EXPECT_EQ(r["baselines"]["demonstrator"].size(), 1u);
  const std::string md = tables_markdown(r);
  for (const char* s : {"Table I", "Table II", "Table III", "seq2seq", "random exploration"})
    EXPECT_NE(md.find(s), std::string::npos) << s;
  // Seq2Seq has no aligned space: it has no Table I row.
  EXPECT_EQ(md.substr(0, md.find("Table II")).find("| seq2seq"), std::string::npos);
  for (const char* f : {"results.json", "results.md", "captions.png", "generated.png",
                        "runs/distributional-s1.model", "runs/seq2seq-s1.model"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  // The done head (not in the joint loss) is trained afterwards on each run's encoder.
  for (const char* f : {"runs/distributional-s1.model", "runs/seq2seq-s1.model"})
    EXPECT_TRUE(heads::Heads::load((dir / "out" / f).string()).config.done.enabled) << f;
  // Again: the bundles are reused, and the figures are the same.
  const json again = run_tables(spec, o);
  EXPECT_FALSE(again["runs"][0]["per_seed"][0]["trained"].get<bool>());
  EXPECT_EQ(again["runs"][0]["per_seed"][0]["caption"], r["runs"][0]["per_seed"][0]["caption"]);
  fs::remove_all(dir);
}

TEST(Tables, BadSpecsFailClearly) {
  const fs::path dir = fs::path(CLASP_BINARY_DIR) / "tables_test_bad";
  fs::create_directories(dir);
  write(dir / "dist.json", tiny_clasp("distributional"));
  auto expect_bad = [&](json spec, const char* why) {
    EXPECT_THROW(TablesSpec::load(write(dir / "spec.json", spec)), Error) << why;
  };
  json s = tiny_spec();
  s["runs"] = json::array({{{"name", "x"}, {"config", "dist.json"}}});
  EXPECT_NO_THROW(TablesSpec::load(write(dir / "spec.json", s)));
  json bad = s;
  bad["bogus"] = 1;
  expect_bad(bad, "unknown key");
  bad = s;
  bad["runs"][0]["betas"] = {0, 0, 0};
  expect_bad(bad, "all betas 0");
  bad = s;
  bad["runs"][0]["config"] = "missing.json";
  expect_bad(bad, "missing config");
  bad = s;
  bad["runs"] = json::array();
  expect_bad(bad, "no runs");
  bad = s;
  bad["seeds"] = json::array();
  expect_bad(bad, "no seeds");
  bad = s;
  bad["aux"] = {{"lm", {{"dimm", 3}}}};
  expect_bad(bad, "bad aux config");
  EXPECT_THROW(TablesSpec::load((dir / "nope.json").string()), Error);
  fs::remove_all(dir);
}

// The shipped spec patches the shipped CLASP configs into valid joint configs: a key a config
// gains (such as train.text_negatives_after) must not make `clasp-eval ablations` refuse it.
TEST(Tables, ShippedSpecLoadsTheShippedConfigs) {
  const TablesSpec s = TablesSpec::load(std::string(CLASP_SOURCE_DIR) + "/experiments/configs/tables.json");
  ASSERT_FALSE(s.runs.empty());
  for (const auto& run : s.runs) EXPECT_TRUE(fs::exists(run.config)) << run.name;
}

}  // namespace
}  // namespace clasp::experiments
