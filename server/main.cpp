// clasp-server: the clasp daemon. Flags override the JSON config (deploy/clasp.json).
//   clasp-server --config deploy/clasp.json [--domain N] [--profile XML] [--workers N] ...
#include <cstdio>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/error.h"
#include "common/heap.h"
#include "server/config.h"
#include "server/daemon.h"

int main(int argc, char** argv) {
  clasp::keep_freed_memory_for_reuse();  // before the workers start: common/heap.h
  CLI::App app{"clasp-server: CLASP retrieval, captioning and ingest over Fast DDS (loopback by default)"};
  std::string config_path, profile, model, captioner, index_dir, server_id, log_level;
  int domain = -2, shard = -1, num_shards = -1, workers = -1, queue = -1;
  bool print_config = false;
  app.add_option("--config", config_path, "JSON config file (see deploy/clasp.json)");
  app.add_option("--domain", domain, "DDS domain id 0..230 (default: $CLASP_DDS_DOMAIN, else 0)");
  app.add_option("--profile", profile, "Fast DDS XML profile with a clasp_participant profile");
  app.add_option("--model", model, "trained model file (CLASPMDL)");
  app.add_option("--captioner", captioner, "captioning heads, or a model file bundling them; \"none\" turns captioning off");
  app.add_option("--index-dir", index_dir, "directory of the index and its log");
  app.add_option("--server-id", server_id, "name of this daemon in replies and status");
  app.add_option("--shard", shard, "shard served by this daemon");
  app.add_option("--num-shards", num_shards, "number of shards in the deployment");
  app.add_option("--workers", workers, "worker threads");
  app.add_option("--queue", queue, "work queue capacity (beyond it requests get a busy reply)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  app.add_flag("--print-config", print_config, "print the effective config as JSON and exit");
  CLI11_PARSE(app, argc, argv);
  // Logs go to stderr; stdout carries only the "ready" line (and --print-config).
  spdlog::set_default_logger(spdlog::stderr_color_mt("clasp-server"));
  try {
    clasp::server::ServerConfig c;
    if (!config_path.empty()) c = clasp::server::load_config(config_path);
    if (domain != -2) c.dds.domain = domain;
    if (!profile.empty()) c.dds.profile = profile;
    if (!model.empty()) c.model = model;
    if (!captioner.empty()) c.captioner = captioner == "none" ? "" : captioner;
    if (!index_dir.empty()) c.index_dir = index_dir;
    if (!server_id.empty()) c.server_id = server_id;
    if (shard >= 0) c.shard = static_cast<uint32_t>(shard);
    if (num_shards >= 0) c.num_shards = static_cast<uint32_t>(num_shards);
    if (workers >= 0) c.dds.workers = static_cast<uint32_t>(workers);
    if (queue >= 0) c.dds.queue_capacity = static_cast<uint32_t>(queue);
    if (!log_level.empty()) c.log_level = log_level;
    clasp::server::validate_config(c);
    if (print_config) {
      std::printf("%s\n", clasp::server::config_to_json(c).dump(2).c_str());
      return 0;
    }
    return clasp::server::run_daemon(c);
  } catch (const clasp::Error& e) {
    spdlog::critical("{} ({})", e.what(), clasp::error_code_name(e.code()));
    return 2;
  }
}
