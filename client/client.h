// The clasp client library: typed synchronous calls over DDS with timeouts and reply matching.
//
// Every daemon in the domain receives every request (DDS fan-out). A retrieval is therefore a
// scatter/gather: the client waits for one reply from each matched daemon (one per shard) and
// merges their top-k lists (score descending, ties by ascending id). Ingest goes to one shard;
// captions are answered by one daemon (the owning shard for an id, shard 0 otherwise).
//
// Replies are matched by (client_id, request_id) in the payload. The client reads replies only in
// its reply lane's partition (idl/endpoint.h), so it sees its own and those of the few clients
// sharing its lane, and drops the latter. Until a service has answered once, a request with no
// reply after resend_after_s is resent once with the same request id (G3: the very first reply can
// be lost while discovery completes); the daemon de-duplicates ingests, the client de-duplicates
// replies per daemon.
//
// Transport failures (no daemon, timeout) throw clasp::Error(kIo); service errors come back as a
// reply whose info.status says why.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "idl/api.h"

namespace clasp::client {

struct ClientOptions {
  int domain = -1;               // -1: $CLASP_DDS_DOMAIN, else 0
  std::string profile;           // Fast DDS XML; "" = $CLASP_DDS_PROFILE, else built-in loopback
  double timeout_s = 10.0;       // per call
  double discovery_timeout_s = 5.0;  // how long a call waits for a first daemon to match
  double resend_after_s = 0.5;   // G3
  uint32_t deadline_ms = 0;      // sent to the daemon: drop work queued longer than this (0 = none)
  std::string client_id;         // "" = hostname-pid-random
  uint32_t reply_lanes = api::kReplyLanes;  // the daemons must use the same (idl/endpoint.h)
};

class Client {
 public:
  /// Joins the domain; does not wait for daemons (calls do).
  explicit Client(ClientOptions options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Waits until at least `n` daemons are matched on every service in both directions.
  bool wait_for_servers(size_t n, double timeout_s);
  /// Daemons currently matched on the retrieval service.
  size_t matched_servers() const;

  /// Scatter/gather top-k over every matched daemon. If fewer daemons matched than the replies'
  /// num_shards, waits for the rest (discovery_timeout_s) and asks again once. If some still do not
  /// answer the merged reply carries what arrived and says so in info.message; none: throws.
  api::RetrieveReply retrieve(const api::RetrieveRequest& request);
  api::CaptionReply caption(const api::CaptionRequest& request);
  api::IngestReply ingest(const api::IngestRequest& request);
  /// One status per matched daemon, sorted by shard then server id.
  std::vector<api::StatusReply> status();

  const std::string& client_id() const;
  /// Replies received that belonged to other clients (diagnostics).
  uint64_t foreign_replies() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Merges per-shard top-k lists: score descending, ties by ascending id, first k.
std::vector<api::Hit> merge_top_k(const std::vector<std::vector<api::Hit>>& lists, size_t k);

}  // namespace clasp::client
