#include "idl/convert.h"

namespace clasp::api {

const char* status_name(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid_argument";
    case Status::kNotFound: return "not_found";
    case Status::kCorrupt: return "corrupt";
    case Status::kUnsupported: return "unsupported";
    case Status::kIo: return "io";
    case Status::kBusy: return "busy";
    case Status::kInternal: return "internal";
  }
  return "unknown";
}

}  // namespace clasp::api

namespace clasp::wire {

clasp_wire::StatusCode to_wire(api::Status s) { return static_cast<clasp_wire::StatusCode>(static_cast<int>(s)); }

api::Status from_wire(clasp_wire::StatusCode s) {
  const int v = static_cast<int>(s);
  // A newer peer may send a code we do not know: report it as internal rather than trusting it.
  if (v < 0 || v > static_cast<int>(api::Status::kInternal)) return api::Status::kInternal;
  return static_cast<api::Status>(v);
}

void to_wire(const api::ReplyInfo& in, clasp_wire::ReplyHeader& out) {
  out.status(to_wire(in.status));
  out.message(in.message);
  out.server_id(in.server_id);
  out.shard(in.shard);
  out.num_shards(in.num_shards);
  out.service_us(in.service_us);
}

api::ReplyInfo from_wire(const clasp_wire::ReplyHeader& in) {
  api::ReplyInfo out;
  out.status = from_wire(in.status());
  out.message = in.message();
  out.server_id = in.server_id();
  out.shard = in.shard();
  out.num_shards = in.num_shards();
  out.service_us = in.service_us();
  return out;
}

void to_wire(const api::Trajectory& in, clasp_wire::Trajectory& out) {
  out.steps(in.steps);
  out.feature_dim(in.feature_dim);
  out.features(in.features);
  out.actions(in.actions);
  std::vector<clasp_wire::Frame> frames(in.frames.size());
  for (size_t i = 0; i < in.frames.size(); ++i)
    frames[i].data(std::vector<uint8_t>(in.frames[i].begin(), in.frames[i].end()));
  out.frames(std::move(frames));
}

api::Trajectory from_wire(const clasp_wire::Trajectory& in) {
  api::Trajectory out;
  out.steps = in.steps();
  out.feature_dim = in.feature_dim();
  out.features = in.features();
  out.actions = in.actions();
  out.frames.reserve(in.frames().size());
  for (const auto& f : in.frames()) out.frames.emplace_back(f.data().begin(), f.data().end());
  return out;
}

void to_wire(const api::RetrieveRequest& in, clasp_wire::RetrieveRequest& out) {
  out.kind(static_cast<clasp_wire::QueryKind>(static_cast<int>(in.kind)));
  out.text(in.text);
  to_wire(in.behaviour, out.behaviour());
  out.embedding().mean(in.embedding.mean);
  out.embedding().sigma(in.embedding.sigma);
  out.k(in.k);
  out.score(in.score);
  out.label_prefix(in.label_prefix);
}

api::RetrieveRequest from_wire(const clasp_wire::RetrieveRequest& in) {
  api::RetrieveRequest out;
  out.kind = static_cast<api::QueryKind>(static_cast<int>(in.kind()));  // validated by the service
  out.text = in.text();
  out.behaviour = from_wire(in.behaviour());
  out.embedding.mean = in.embedding().mean();
  out.embedding.sigma = in.embedding().sigma();
  out.k = in.k();
  out.score = in.score();
  out.label_prefix = in.label_prefix();
  return out;
}

void to_wire(const api::RetrieveReply& in, clasp_wire::RetrieveReply& out) {
  to_wire(in.info, out.header());
  std::vector<clasp_wire::Hit> hits(in.hits.size());
  for (size_t i = 0; i < in.hits.size(); ++i) {
    hits[i].id(in.hits[i].id);
    hits[i].score(in.hits[i].score);
    hits[i].label(in.hits[i].label);
    hits[i].instruction(in.hits[i].instruction);
  }
  out.hits(std::move(hits));
}

api::RetrieveReply from_wire(const clasp_wire::RetrieveReply& in) {
  api::RetrieveReply out;
  out.info = from_wire(in.header());
  out.hits.reserve(in.hits().size());
  for (const auto& h : in.hits()) out.hits.push_back({h.id(), h.score(), h.label(), h.instruction()});
  return out;
}

void to_wire(const api::CaptionRequest& in, clasp_wire::CaptionRequest& out) {
  out.behaviour_id(in.behaviour_id);
  to_wire(in.behaviour, out.behaviour());
  out.beam(in.beam);
  out.n_best(in.n_best);
  out.max_length(in.max_length);
}

api::CaptionRequest from_wire(const clasp_wire::CaptionRequest& in) {
  api::CaptionRequest out;
  out.behaviour_id = in.behaviour_id();
  out.behaviour = from_wire(in.behaviour());
  out.beam = in.beam();
  out.n_best = in.n_best();
  out.max_length = in.max_length();
  return out;
}

void to_wire(const api::CaptionReply& in, clasp_wire::CaptionReply& out) {
  to_wire(in.info, out.header());
  std::vector<clasp_wire::Caption> caps(in.captions.size());
  for (size_t i = 0; i < in.captions.size(); ++i) {
    caps[i].text(in.captions[i].text);
    caps[i].log_prob(in.captions[i].log_prob);
  }
  out.captions(std::move(caps));
}

api::CaptionReply from_wire(const clasp_wire::CaptionReply& in) {
  api::CaptionReply out;
  out.info = from_wire(in.header());
  for (const auto& c : in.captions()) out.captions.push_back({c.text(), c.log_prob()});
  return out;
}

void to_wire(const api::IngestRequest& in, clasp_wire::IngestRequest& out) {
  out.shard(in.shard);
  to_wire(in.behaviour, out.behaviour());
  out.instruction(in.instruction);
  out.label(in.label);
}

api::IngestRequest from_wire(const clasp_wire::IngestRequest& in) {
  api::IngestRequest out;
  out.shard = in.shard();
  out.behaviour = from_wire(in.behaviour());
  out.instruction = in.instruction();
  out.label = in.label();
  return out;
}

void to_wire(const api::IngestReply& in, clasp_wire::IngestReply& out) {
  to_wire(in.info, out.header());
  out.id(in.id);
  out.durable(in.durable);
}

api::IngestReply from_wire(const clasp_wire::IngestReply& in) {
  api::IngestReply out;
  out.info = from_wire(in.header());
  out.id = in.id();
  out.durable = in.durable();
  return out;
}

void to_wire(const api::ServerStatus& in, clasp_wire::ServerStatus& out) {
  out.server_id(in.server_id);
  out.shard(in.shard);
  out.num_shards(in.num_shards);
  out.model_version(in.model_version);
  out.index_version(in.index_version);
  out.index_size(in.index_size);
  out.embed_dim(in.embed_dim);
  out.feature_dim(in.feature_dim);
  out.queue_depth(in.queue_depth);
  out.queue_capacity(in.queue_capacity);
  out.workers(in.workers);
  out.served(in.served);
  out.rejected_busy(in.rejected_busy);
  out.failed(in.failed);
  out.p50_us(in.p50_us);
  out.p99_us(in.p99_us);
  out.uptime_s(in.uptime_s);
}

api::ServerStatus from_wire(const clasp_wire::ServerStatus& in) {
  api::ServerStatus out;
  out.server_id = in.server_id();
  out.shard = in.shard();
  out.num_shards = in.num_shards();
  out.model_version = in.model_version();
  out.index_version = in.index_version();
  out.index_size = in.index_size();
  out.embed_dim = in.embed_dim();
  out.feature_dim = in.feature_dim();
  out.queue_depth = in.queue_depth();
  out.queue_capacity = in.queue_capacity();
  out.workers = in.workers();
  out.served = in.served();
  out.rejected_busy = in.rejected_busy();
  out.failed = in.failed();
  out.p50_us = in.p50_us();
  out.p99_us = in.p99_us();
  out.uptime_s = in.uptime_s();
  return out;
}

void to_wire(const api::StatusReply& in, clasp_wire::StatusReply& out) {
  to_wire(in.info, out.header());
  to_wire(in.status, out.status());
}

api::StatusReply from_wire(const clasp_wire::StatusReply& in) {
  api::StatusReply out;
  out.info = from_wire(in.header());
  out.status = from_wire(in.status());
  return out;
}

}  // namespace clasp::wire
