#include "server/service.h"

#include <algorithm>
#include <exception>

#include <spdlog/spdlog.h>

#include "common/error.h"

namespace clasp::server {

Service::Service(Model& model, Store& store, ServiceOptions options)
    : model_(model), store_(store), options_(std::move(options)) {
  CLASP_CHECK(options_.num_shards >= 1, "num_shards must be >= 1");
  CLASP_CHECK(options_.shard < options_.num_shards, "shard ", options_.shard, " is not below num_shards ",
              options_.num_shards);
  CLASP_CHECK(model_.embed_dim() > 0 && model_.feature_dim() > 0, "model reports a zero width");
  const auto scores = store_.scores();
  CLASP_CHECK(!scores.empty(), "store offers no score");
  if (options_.default_score.empty()) options_.default_score = scores.front();
  CLASP_CHECK(std::find(scores.begin(), scores.end(), options_.default_score) != scores.end(), "default score '",
              options_.default_score, "' is not offered by the store");
}

api::ReplyInfo Service::ok_info() const {
  api::ReplyInfo info;
  info.server_id = options_.server_id;
  info.shard = options_.shard;
  info.num_shards = options_.num_shards;
  return info;
}

api::ReplyInfo Service::error_info(api::Status status, const std::string& message) const {
  api::ReplyInfo info = ok_info();
  info.status = status;
  info.message = message;
  return info;
}

// Runs fn (which fills a Reply) and maps exceptions onto an error reply: clasp::Error keeps its
// code, anything else (a bug below us, bad_alloc) becomes kInternal. Replies carry the time spent.
template <typename Reply, typename Fn>
Reply Service::guarded(Fn&& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  Reply reply;
  try {
    fn(reply);
    reply.info = ok_info();
  } catch (const Error& e) {
    reply = Reply{};
    reply.info = error_info(api::status_from(e.code()), e.what());
  } catch (const std::exception& e) {
    reply = Reply{};
    spdlog::error("internal error: {}", e.what());
    reply.info = error_info(api::Status::kInternal, std::string("internal error: ") + e.what());
  }
  reply.info.service_us = static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
  return reply;
}

api::Embedding Service::encode(const api::Trajectory& t) {
  if (!t.frames.empty()) {
    const std::vector<float> features = model_.encode_frames(t.frames);
    CLASP_CHECK_CODE(features.size() == uint64_t{t.steps} * model_.feature_dim(), ErrorCode::kInternal,
                     "frame encoder returned ", features.size(), " values for ", t.steps, " frames");
    return model_.encode_behaviour(features, t.actions, t.steps);
  }
  return model_.encode_behaviour(t.features, t.actions, t.steps);
}

api::RetrieveReply Service::retrieve(const api::RetrieveRequest& request) {
  return guarded<api::RetrieveReply>([&](api::RetrieveReply& reply) {
    validate(request, options_.limits, model_.feature_dim(), model_.embed_dim());
    const std::string& score = request.score.empty() ? options_.default_score : request.score;
    const auto scores = store_.scores();
    CLASP_CHECK(std::find(scores.begin(), scores.end(), score) != scores.end(), "unknown score '", score, "'");
    api::Embedding query;
    switch (request.kind) {
      case api::QueryKind::kText: query = model_.encode_text(request.text); break;
      case api::QueryKind::kBehaviour: query = encode(request.behaviour); break;
      case api::QueryKind::kEmbedding: query = request.embedding; break;
    }
    reply.hits = store_.search(query, request.k, score, request.label_prefix);
    for (auto& h : reply.hits) h.id = global_id(h.id);
  });
}

api::CaptionReply Service::caption(const api::CaptionRequest& request) {
  return guarded<api::CaptionReply>([&](api::CaptionReply& reply) {
    CLASP_CHECK_CODE(model_.can_caption(), ErrorCode::kUnsupported, "the loaded model has no captioner");
    validate(request, options_.limits, model_.feature_dim());
    api::Embedding z;
    if (request.behaviour.steps == 0) {
      const uint64_t id = request.behaviour_id;
      CLASP_CHECK_CODE(id % options_.num_shards == options_.shard, ErrorCode::kNotFound, "behaviour id ", id,
                       " belongs to shard ", id % options_.num_shards, ", not ", options_.shard);
      auto entry = store_.get(id / options_.num_shards);
      CLASP_CHECK_CODE(entry.has_value(), ErrorCode::kNotFound, "no behaviour with id ", id);
      z = std::move(entry->embedding);
    } else {
      z = encode(request.behaviour);
    }
    reply.captions = model_.caption(z, request.beam, request.n_best, request.max_length);
  });
}

api::IngestReply Service::ingest(const api::IngestRequest& request) {
  return guarded<api::IngestReply>([&](api::IngestReply& reply) {
    CLASP_CHECK(request.shard == options_.shard, "ingest for shard ", request.shard, " reached shard ",
                options_.shard);
    validate(request, options_.limits, model_.feature_dim());
    StoredEntry entry{encode(request.behaviour), request.label, request.instruction};
    const uint64_t local = store_.add(entry);
    reply.id = global_id(local);
    reply.durable = true;  // Store::add returns only once the entry is in its synced log
  });
}

api::ServerStatus Service::status() const {
  api::ServerStatus s;
  s.server_id = options_.server_id;
  s.shard = options_.shard;
  s.num_shards = options_.num_shards;
  s.model_version = model_.version();
  s.index_version = store_.version();
  s.index_size = store_.size();
  s.embed_dim = model_.embed_dim();
  s.feature_dim = model_.feature_dim();
  s.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s;
}

void Service::flush() { store_.flush(); }

}  // namespace clasp::server
