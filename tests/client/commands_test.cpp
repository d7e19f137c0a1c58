// The CLI's subcommands (client/commands.h) against an in-process daemon on loopback: what each
// prints (JSON) and returns, the n-best a caption request carries, and error replies as exit 1.
#include "client/commands.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "idl/limits.h"
#include "sim/episode_io.h"
#include "sim/generate.h"
#include "tests/support/loopback_daemon.h"

namespace clasp::client {
namespace {

using server::testing::LoopbackDaemon;
using server::testing::make_trajectory;

// Runs fn with stdout captured; returns (exit code, what it printed).
template <typename Fn>
std::pair<int, std::string> captured(Fn&& fn) {
  ::testing::internal::CaptureStdout();
  const int rc = fn();
  std::fflush(stdout);
  return {rc, ::testing::internal::GetCapturedStdout()};
}

void ingest(LoopbackDaemon& d, int n) {
  for (int i = 0; i < n; ++i) {
    api::IngestRequest r;
    r.behaviour = make_trajectory(3, d.model.feature_dim(), 0.1f * static_cast<float>(i));
    r.label = "l" + std::to_string(i);
    r.instruction = "do l" + std::to_string(i);
    ASSERT_TRUE(d.service.ingest(r).info.ok());
  }
}

TEST(CaptionNBest, DefaultIsCappedAtTheBeamAndAGivenValuePassesThrough) {
  EXPECT_EQ(caption_n_best(5, std::nullopt), api::kRequestDefaults.n_best);
  EXPECT_EQ(caption_n_best(1, std::nullopt), 1u);
  EXPECT_EQ(caption_n_best(2, 7u), 7u);  // the daemon refuses it, not the CLI
}

TEST(Commands, QueryCaptionAndStatusPrintTheRepliesAsJson) {
  LoopbackDaemon d(60);
  ingest(d, 6);
  Client c(d.client_options());
  ASSERT_TRUE(c.wait_for_servers(1, 10));

  auto [rc, out] = captured([&] { return cmd_query(c, "push the red moon", 4, "", true); });
  ASSERT_EQ(rc, 0) << out;
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["query"], "push the red moon");
  ASSERT_EQ(j["hits"].size(), 4u);
  EXPECT_EQ(j["info"]["status"], "ok");
  api::RetrieveRequest q;
  q.text = "push the red moon";
  q.k = 4;
  const auto local = d.service.retrieve(q);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(j["hits"][i]["id"], local.hits[i].id);

  std::tie(rc, out) = captured([&] { return cmd_caption(c, "2", 5, std::nullopt, true); });
  ASSERT_EQ(rc, 0) << out;
  j = nlohmann::json::parse(out);
  EXPECT_EQ(j["captions"].size(), api::kRequestDefaults.n_best);
  std::tie(rc, out) = captured([&] { return cmd_caption(c, "2", 1, std::nullopt, true); });
  EXPECT_EQ(nlohmann::json::parse(out)["captions"].size(), 1u);

  std::tie(rc, out) = captured([&] { return cmd_status(c, true); });
  ASSERT_EQ(rc, 0);
  j = nlohmann::json::parse(out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["index_size"], 6);
  EXPECT_EQ(j[0]["feature_dim"], 4);
}

TEST(Commands, ErrorRepliesExitOneWithTheStatus) {
  LoopbackDaemon d(61);
  ingest(d, 2);
  Client c(d.client_options());
  ASSERT_TRUE(c.wait_for_servers(1, 10));
  auto [rc, out] = captured([&] { return cmd_query(c, " ", 3, "", true); });
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(nlohmann::json::parse(out)["info"]["status"], "invalid_argument");
  // n_best above the beam: validated once, by the daemon.
  std::tie(rc, out) = captured([&] { return cmd_caption(c, "0", 2, 3u, true); });
  EXPECT_EQ(rc, 1);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["info"]["status"], "invalid_argument");
  EXPECT_NE(j["info"]["message"].get<std::string>().find("n_best"), std::string::npos) << j.dump();
  std::tie(rc, out) = captured([&] { return cmd_query(c, "fine", api::RequestLimits{}.max_k + 1, "", true); });
  EXPECT_EQ(rc, 1);
}

TEST(Commands, IngestThenCaptionAndEvalADataset) {
  const std::string dir = std::filesystem::temp_directory_path() / ("clasp-commands-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  sim::GenerateConfig g;
  g.episodes = 6;
  g.seed = 9;
  g.max_steps = 40;
  const sim::Dataset ds = sim::generate_dataset(g, [] { return sim::make_true_state_features(); });
  sim::save_dataset(dir, ds);
  LoopbackDaemon d(62, static_cast<uint32_t>(ds.episodes[0].feature_dim));
  Client c(d.client_options());
  ASSERT_TRUE(c.wait_for_servers(1, 10));

  auto [rc, out] = captured([&] { return cmd_ingest(c, dir, false, true); });
  ASSERT_EQ(rc, 0) << out;
  auto j = nlohmann::json::parse(out.substr(out.find('{')));  // after the progress bar, if any
  EXPECT_EQ(j["ingested"], 6);
  EXPECT_EQ(j["failed"], 0);
  EXPECT_EQ(d.store.size(), 6u);
  EXPECT_EQ(d.store.get(3)->label, ds.episodes[3].label.key());

  std::tie(rc, out) = captured([&] { return cmd_caption(c, dir + ":3", 4, 2u, true); });
  ASSERT_EQ(rc, 0) << out;
  j = nlohmann::json::parse(out);
  EXPECT_EQ(j["captions"].size(), 2u);
  EXPECT_NE(j["episode"].get<std::string>().find(ds.episodes[3].instruction), std::string::npos);
  EXPECT_THROW(cmd_caption(c, dir + ":6", 4, std::nullopt, true), Error);  // no episode 6

  std::tie(rc, out) = captured([&] { return cmd_eval(c, dir, {1, 5}, "", 4, true); });
  ASSERT_EQ(rc, 0) << out;
  j = nlohmann::json::parse(out);
  EXPECT_EQ(j["queries"], 4);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["dataset"], dir);
  EXPECT_GE(j["recall"]["R@5"].get<double>(), j["recall"]["R@1"].get<double>());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace clasp::client
