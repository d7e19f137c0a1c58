// The `clasp` CLI against a real daemon: ingest a simulator dataset over DDS, then status, query
// and eval print consistent JSON.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/generate.h"
#include "sim/instructions.h"
#include "tests/e2e/daemon_process.h"
#include "tests/server/dds_domain.h"

namespace clasp {
namespace {

std::string run(const std::string& cmd, int* rc) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *rc = WEXITSTATUS(::pclose(p));
  return out;
}

TEST(Cli, IngestSimulatorDatasetThenQueryAndEval) {
  const std::string dir = std::filesystem::temp_directory_path() / ("clasp-cli-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  sim::GenerateConfig g;
  g.episodes = 12;
  g.seed = 5;
  g.max_steps = 60;
  const sim::Dataset ds = sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  ASSERT_EQ(ds.episodes.size(), 12u);
  sim::save_dataset(dir + "/data", ds);

  const int domain = testing::unique_domain(40);
  // The shipped model (its features are the sim's state vector) and its captioning heads, bundled
  // in the same file, as deploy/clasp.json serves them.
  const std::string model = std::string(CLASP_SOURCE_DIR) + "/deploy/data/clasp-default.model";
  std::vector<std::string> args = {"--domain", std::to_string(domain), "--model", model, "--captioner", model,
                                   "--index-dir", dir + "/index", "--log-level", "warn"};
  testing::DaemonProcess daemon(std::string(CLASP_BINARY_DIR) + "/server/clasp-server", args, dir + ".log");
  ASSERT_FALSE(daemon.wait_ready().empty());
  const std::string cli = std::string(CLASP_BINARY_DIR) + "/client/clasp --domain " + std::to_string(domain) + " ";
  int rc = -1;
  auto j = nlohmann::json::parse(run(cli + "ingest " + dir + "/data --json 2>/dev/null", &rc));
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(j["ingested"], 12);
  EXPECT_EQ(j["failed"], 0);

  j = nlohmann::json::parse(run(cli + "status --json", &rc));
  EXPECT_EQ(rc, 0);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["index_size"], 12);

  j = nlohmann::json::parse(run(cli + "query 'push the red moon to the top left corner' -k 5 --json", &rc));
  EXPECT_EQ(rc, 0);
  ASSERT_EQ(j["hits"].size(), 5u);
  for (const auto& h : j["hits"]) EXPECT_FALSE(h["label"].get<std::string>().empty());

  j = nlohmann::json::parse(run(cli + "eval --data " + dir + "/data --k 1,5,10 --json", &rc));
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(j["queries"], 12);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_GE(j["recall"]["R@10"].get<double>(), j["recall"]["R@1"].get<double>());

  // Captions of ingested behaviours: by id, n-best with finite, descending log-probabilities and
  // lower-case words; by the same episode's trajectory, the same captions.
  {
    int parsed = 0;
    for (int id : {0, 5, 11}) {
      j = nlohmann::json::parse(run(cli + "caption " + std::to_string(id) + " --beam 5 --n-best 3 --json", &rc));
      EXPECT_EQ(rc, 0) << j.dump();
      ASSERT_EQ(j["captions"].size(), 3u) << j.dump();
      // Best first in the heads' order: re-ranked in the aligned space (the shipped heads) or by
      // log-probability; server_clasp_model_adapter_test checks both orders.
      for (const auto& cap : j["captions"]) {
        const double lp = cap["log_prob"].get<double>();
        const std::string text = cap["text"].get<std::string>();
        EXPECT_TRUE(std::isfinite(lp) && lp < 0) << j.dump();
        ASSERT_FALSE(text.empty());
        EXPECT_EQ(text.find_first_not_of("abcdefghijklmnopqrstuvwxyz "), std::string::npos) << text;
        EXPECT_EQ(text.find("  "), std::string::npos) << text;
        EXPECT_NE(text.front(), ' ');
        EXPECT_NE(text.back(), ' ');
      }
      parsed += sim::parse_instruction(j["captions"][0]["text"].get<std::string>()).has_value();
      const auto by_traj = nlohmann::json::parse(
          run(cli + "caption " + dir + "/data:" + std::to_string(id) + " --beam 5 --n-best 3 --json", &rc));
      EXPECT_EQ(rc, 0);
      EXPECT_EQ(by_traj["captions"], j["captions"]);
    }
    // The captioner speaks the instruction grammar most of the time (85 % on unseen, docs/captioning.md).
    EXPECT_GE(parsed, 1);
  }
  // n_best above the beam is the daemon's to refuse (an error reply, exit 1); without --n-best the
  // CLI asks for at most the beam.
  run(cli + "caption 0 --beam 2 --n-best 3 2>/dev/null", &rc);
  EXPECT_EQ(rc, 1);
  j = nlohmann::json::parse(run(cli + "caption 0 --beam 1 --json", &rc));
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(j["captions"].size(), 1u);

  // A bad request through the CLI: an error reply (exit 1), the daemon keeps serving.
  run(cli + "query ' ' 2>/dev/null", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_TRUE(daemon.alive());
  EXPECT_EQ(daemon.terminate(), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clasp
