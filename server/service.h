// The clasp service without transport: retrieval, captioning, ingest and status on the plain
// structs of idl/api.h. Every call validates its request first and turns any clasp::Error into an
// error reply (status + message), so bad input never escapes as an exception or a crash. The DDS
// layer (server/dds_server.h) only moves these structs over the wire.
//
// Ids: the store numbers its entries 0, 1, 2, ... (local ids); the service publishes
// global = local * num_shards + shard, so several daemons serving shards of one collection hand out
// distinct ids and a client can merge their top-k lists.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "idl/api.h"
#include "server/engine.h"
#include "server/validate.h"

namespace clasp::server {

struct ServiceOptions {
  Limits limits;
  uint32_t shard = 0;       // this daemon's shard, < num_shards
  uint32_t num_shards = 1;
  std::string server_id = "clasp";
  std::string default_score;  // "" = the store's first score
};

class Service {
 public:
  /// `model` and `store` must outlive the service. Throws if the options or shapes disagree.
  Service(Model& model, Store& store, ServiceOptions options);

  /// Top-k behaviours for a text, behaviour or embedding query.
  api::RetrieveReply retrieve(const api::RetrieveRequest& request);
  /// Captions (n-best with log-probabilities) for a behaviour or an indexed id.
  api::CaptionReply caption(const api::CaptionRequest& request);
  /// Encodes and durably adds one behaviour; the reply carries its global id.
  api::IngestReply ingest(const api::IngestRequest& request);
  /// Model/index versions and sizes; queue and latency fields are left for the transport to fill.
  api::ServerStatus status() const;
  /// Flushes the store (shutdown).
  void flush();

  /// An error reply's info for `status`/`message`, stamped with this server's identity.
  api::ReplyInfo error_info(api::Status status, const std::string& message) const;
  uint64_t global_id(uint64_t local) const { return local * options_.num_shards + options_.shard; }
  const ServiceOptions& options() const { return options_; }

 private:
  api::ReplyInfo ok_info() const;
  api::Embedding encode(const api::Trajectory& t);
  template <typename Reply, typename Fn>
  Reply guarded(Fn&& fn);

  Model& model_;
  Store& store_;
  ServiceOptions options_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace clasp::server
