// The clasp service API as plain structs: what the service core (server/service.h) takes and
// returns, and what the client library hands to callers. Nothing here knows of DDS; idl/convert.h
// maps these one-to-one onto the fastddsgen types of idl/*.idl.
//
// Shapes: a trajectory of T steps carries features (T x feature_dim, row-major floats) or T encoded
// frames (PNG/JPEG bytes), and actions (T x 2, row-major). Embeddings are diagonal Gaussians of
// embed_dim means and embed_dim standard deviations. Field defaults and ranges: idl/limits.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/error.h"
#include "idl/limits.h"

namespace clasp::api {

/// Reply lanes of the wire protocol: replies travel in one of this many DDS partitions, chosen by
/// the client id, so a client receives few replies but its own (idl/endpoint.h). Daemons and
/// clients must agree; 1 = every reply to every client.
inline constexpr uint32_t kReplyLanes = 8;

/// Reply status; values 1..7 equal clasp::ErrorCode, 0 is success.
enum class Status : int {
  kOk = 0,
  kInvalidArgument = 1,
  kNotFound = 2,
  kCorrupt = 3,
  kUnsupported = 4,
  kIo = 5,
  kBusy = 6,
  kInternal = 7,
};

/// Maps a library error code onto the reply status.
inline Status status_from(ErrorCode code) { return static_cast<Status>(static_cast<int>(code)); }
/// "ok", "invalid_argument", ... for logs and the CLI.
const char* status_name(Status s);

/// Fields every reply carries.
struct ReplyInfo {
  Status status = Status::kOk;
  std::string message;      // empty on success
  std::string server_id;    // daemon that answered
  uint32_t shard = 0;
  uint32_t num_shards = 1;
  uint64_t service_us = 0;  // dequeue -> reply, microseconds
  bool ok() const { return status == Status::kOk; }
};

struct Trajectory {
  uint32_t steps = 0;                        // T
  uint32_t feature_dim = 0;                  // 0 when frames are given
  std::vector<float> features;               // T x feature_dim
  std::vector<std::vector<uint8_t>> frames;  // T encoded images
  std::vector<float> actions;                // T x 2
};

struct Embedding {
  std::vector<float> mean;   // embed_dim
  std::vector<float> sigma;  // embed_dim, > 0
};

enum class QueryKind : int { kText = 0, kBehaviour = 1, kEmbedding = 2 };

struct RetrieveRequest {
  QueryKind kind = QueryKind::kText;
  std::string text;
  Trajectory behaviour;
  Embedding embedding;
  uint32_t k = kRequestDefaults.k;
  std::string score;         // "" = the server's default
  std::string label_prefix;  // optional filter
};

struct Hit {
  uint64_t id = 0;
  float score = 0;           // higher is better
  std::string label;
  std::string instruction;
  bool operator==(const Hit&) const = default;
};

struct RetrieveReply {
  ReplyInfo info;
  std::vector<Hit> hits;     // best first; ties by ascending id
};

struct CaptionRequest {
  uint64_t behaviour_id = 0;  // caption an indexed behaviour when behaviour.steps == 0
  Trajectory behaviour;
  uint32_t beam = kRequestDefaults.beam;
  uint32_t n_best = kRequestDefaults.n_best;
  uint32_t max_length = kRequestDefaults.max_length;  // tokens
};

struct Caption {
  std::string text;
  float log_prob = 0;         // natural log, summed over tokens
  bool operator==(const Caption&) const = default;
};

struct CaptionReply {
  ReplyInfo info;
  std::vector<Caption> captions;
};

struct IngestRequest {
  uint32_t shard = 0;         // only the daemon serving this shard takes it
  Trajectory behaviour;
  std::string instruction;
  std::string label;
};

struct IngestReply {
  ReplyInfo info;
  uint64_t id = 0;
  bool durable = false;       // in the synced index log: survives kill -9
};

struct ServerStatus {
  std::string server_id;
  uint32_t shard = 0;
  uint32_t num_shards = 1;
  std::string model_version;
  std::string index_version;
  uint64_t index_size = 0;
  uint32_t embed_dim = 0;
  uint32_t feature_dim = 0;
  uint32_t queue_depth = 0;
  uint32_t queue_capacity = 0;
  uint32_t workers = 0;
  uint64_t served = 0;
  uint64_t rejected_busy = 0;
  uint64_t failed = 0;
  float p50_us = 0;
  float p99_us = 0;
  double uptime_s = 0;
};

struct StatusReply {
  ReplyInfo info;
  ServerStatus status;
};

}  // namespace clasp::api
