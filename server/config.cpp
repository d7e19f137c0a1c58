#include "server/config.h"

#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_config.h"

namespace clasp::server {

using nlohmann::json;

namespace {

std::string resolve(const std::string& p, const std::string& base) {
  if (p.empty() || base.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(base) / p).lexically_normal().string();
}

// Strict section reads (common/json_config.h), errors prefixed "config".
void check_keys(const json& j, const std::vector<std::string_view>& allowed, const char* where) {
  json_config::only_keys(j, "config", where, allowed);
}

template <typename T>
void get(const json& j, const char* key, T& out) {
  json_config::read(j, "config", key, out);
}

}  // namespace

ServerConfig config_from_json(const json& j, const std::string& base_dir) {
  ServerConfig c;
  check_keys(j, {"server_id", "model", "captioner", "index", "shard", "num_shards", "dds", "limits", "log_level"}, "config");
  get(j, "server_id", c.server_id);
  get(j, "model", c.model);
  get(j, "captioner", c.captioner);
  get(j, "shard", c.shard);
  get(j, "num_shards", c.num_shards);
  get(j, "log_level", c.log_level);
  if (j.contains("index")) {
    const json& ix = j["index"];
    check_keys(ix, {"type", "dir", "score"}, "index");
    get(ix, "type", c.index_type);
    get(ix, "dir", c.index_dir);
    get(ix, "score", c.score);
  }
  if (j.contains("dds")) {
    const json& d = j["dds"];
    check_keys(d, {"domain", "profile", "workers", "queue_capacity", "health_period_s"}, "dds");
    get(d, "domain", c.dds.domain);
    get(d, "profile", c.dds.profile);
    get(d, "workers", c.dds.workers);
    get(d, "queue_capacity", c.dds.queue_capacity);
    get(d, "health_period_s", c.dds.health_period_s);
  }
  if (j.contains("limits")) {
    const json& l = j["limits"];
    std::vector<std::string_view> keys;
    api::for_each_limit(c.limits, [&](const char* name, auto&) { keys.push_back(name); });
    check_keys(l, keys, "limits");
    api::for_each_limit(c.limits, [&](const char* name, auto& value) { get(l, name, value); });
  }
  c.model = resolve(c.model, base_dir);
  c.captioner = resolve(c.captioner, base_dir);
  c.index_dir = resolve(c.index_dir, base_dir);
  c.dds.profile = resolve(c.dds.profile, base_dir);
  validate_config(c);
  return c;
}

ServerConfig load_config(const std::string& path) {
  const json j = json_config::load_file(path, "config file");
  try {
    return config_from_json(j, std::filesystem::absolute(path).parent_path().string());
  } catch (const Error& e) {
    throw Error(e.code(), path + ": " + e.what());
  }
}

json config_to_json(const ServerConfig& c) {
  json limits = json::object();
  api::for_each_limit(c.limits, [&](const char* name, const auto& value) { limits[name] = value; });
  return json{{"server_id", c.server_id},
              {"model", c.model},
              {"captioner", c.captioner},
              {"index", {{"type", c.index_type}, {"dir", c.index_dir}, {"score", c.score}}},
              {"shard", c.shard},
              {"num_shards", c.num_shards},
              {"dds",
               {{"domain", c.dds.domain},
                {"profile", c.dds.profile},
                {"workers", c.dds.workers},
                {"queue_capacity", c.dds.queue_capacity},
                {"health_period_s", c.dds.health_period_s}}},
              {"limits", limits},
              {"log_level", c.log_level}};
}

void validate_config(const ServerConfig& c) {
  CLASP_CHECK(!c.server_id.empty(), "server_id is empty");
  CLASP_CHECK(!c.model.empty(), "model is empty");
  CLASP_CHECK(c.num_shards >= 1 && c.num_shards <= 1024, "num_shards = ", c.num_shards, " is outside 1..1024");
  CLASP_CHECK(c.shard < c.num_shards, "shard ", c.shard, " is not below num_shards ", c.num_shards);
  CLASP_CHECK(c.dds.domain >= -1 && c.dds.domain <= 230, "dds.domain = ", c.dds.domain, " is outside -1..230");
  CLASP_CHECK(c.dds.workers >= 1 && c.dds.workers <= 256, "dds.workers = ", c.dds.workers, " is outside 1..256");
  CLASP_CHECK(c.dds.queue_capacity >= 1 && c.dds.queue_capacity <= 100000, "dds.queue_capacity = ",
              c.dds.queue_capacity, " is outside 1..100000");
  CLASP_CHECK(c.dds.health_period_s >= 0 && c.dds.health_period_s <= 3600, "dds.health_period_s out of range");
  validate_limits(c.limits);
  static const std::set<std::string> levels = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  CLASP_CHECK(levels.count(c.log_level), "log_level '", c.log_level, "' is not a spdlog level");
}

}  // namespace clasp::server
