// The daemon's configuration: a plain struct with defaults, read from JSON (deploy/clasp.json),
// with command-line flags applied on top by the caller. Relative paths in a config file are
// resolved against the file's directory.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "server/dds_server.h"
#include "server/validate.h"

namespace clasp::server {

struct ServerConfig {
  std::string server_id = "clasp-0";
  // Model: a ClaspModel checkpoint (CLASPMDL file).
  std::string model = "data/clasp-default.model";
  // Captioning heads trained on that model (a heads file or a bundle carrying them, as the shipped
  // model does); "" = no captioner, caption requests are answered kUnsupported.
  std::string captioner = "";
  // Index: an index/factory.h string ("Flat", "HNSW32,ef=64").
  std::string index_type = "Flat";
  std::string index_dir = "";        // where the index and its log live; "" = memory only
  std::string score = "";            // default score; "" = the index's first
  uint32_t shard = 0;
  uint32_t num_shards = 1;
  DdsServerOptions dds;              // domain, profile, workers, queue_capacity, health_period_s
  Limits limits;                     // request limits (idl/limits.h)
  std::string log_level = "info";    // spdlog level name
};

/// Parses a JSON object; unknown keys are an error (a typo must not silently fall back to a default).
ServerConfig config_from_json(const nlohmann::json& j, const std::string& base_dir = "");
/// Reads and parses `path`; throws kNotFound / kInvalidArgument naming the file.
ServerConfig load_config(const std::string& path);
/// The config as JSON (for `--print-config` and logs).
nlohmann::json config_to_json(const ServerConfig& c);
/// Throws kInvalidArgument on inconsistent values (shard >= num_shards, zero workers, ...).
void validate_config(const ServerConfig& c);

}  // namespace clasp::server
