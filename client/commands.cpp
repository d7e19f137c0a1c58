#include "client/commands.h"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "client/dataset.h"
#include "client/eval.h"
#include "common/error.h"
#include "common/progress.h"
#include "sim/episode_io.h"

namespace clasp::client {

using nlohmann::json;

namespace {

json info_json(const api::ReplyInfo& i) {
  return {{"status", api::status_name(i.status)}, {"message", i.message}, {"server_id", i.server_id},
          {"shard", i.shard}, {"num_shards", i.num_shards}, {"service_us", i.service_us}};
}

int report_error(const api::ReplyInfo& i, bool as_json) {
  if (as_json) std::printf("%s\n", json{{"info", info_json(i)}}.dump(2).c_str());
  else std::fprintf(stderr, "clasp: %s: %s\n", api::status_name(i.status), i.message.c_str());
  return 1;
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (ch < '0' || ch > '9') return false;
  return true;
}

}  // namespace

int cmd_query(Client& c, const std::string& text, uint32_t k, const std::string& score, bool as_json) {
  api::RetrieveRequest req;
  req.kind = api::QueryKind::kText;
  req.text = text;
  req.k = k;
  req.score = score;
  const api::RetrieveReply rep = c.retrieve(req);
  if (!rep.info.ok()) return report_error(rep.info, as_json);
  if (as_json) {
    json hits = json::array();
    for (const auto& h : rep.hits)
      hits.push_back({{"id", h.id}, {"score", h.score}, {"label", h.label}, {"instruction", h.instruction}});
    std::printf("%s\n", json{{"query", text}, {"info", info_json(rep.info)}, {"hits", hits}}.dump(2).c_str());
    return 0;
  }
  std::printf("query: %s\n", text.c_str());
  if (!rep.info.message.empty()) std::printf("note: %s\n", rep.info.message.c_str());
  for (size_t i = 0; i < rep.hits.size(); ++i)
    std::printf("%2zu. id %-8llu score %8.4f  %-40s %s\n", i + 1, static_cast<unsigned long long>(rep.hits[i].id),
                rep.hits[i].score, rep.hits[i].label.c_str(), rep.hits[i].instruction.c_str());
  if (rep.hits.empty()) std::printf("(no behaviours indexed)\n");
  return 0;
}

uint32_t caption_n_best(uint32_t beam, std::optional<uint32_t> n_best) {
  return n_best ? *n_best : std::min(api::kRequestDefaults.n_best, beam);
}

int cmd_caption(Client& c, const std::string& episode, uint32_t beam, std::optional<uint32_t> n_best, bool as_json) {
  api::CaptionRequest req;
  req.beam = beam;
  req.n_best = caption_n_best(beam, n_best);
  std::string what = episode;
  if (all_digits(episode)) {
    req.behaviour_id = std::stoull(episode);
  } else {
    std::string dir = episode;
    size_t index = 0;
    const auto colon = episode.rfind(':');
    if (colon != std::string::npos && all_digits(episode.substr(colon + 1))) {
      dir = episode.substr(0, colon);
      index = std::stoull(episode.substr(colon + 1));
    }
    const sim::Dataset ds = sim::load_dataset(dir);
    CLASP_CHECK(index < ds.episodes.size(), "dataset ", dir, " has ", ds.episodes.size(), " episodes; no episode ",
                index);
    req.behaviour = to_trajectory(ds.episodes[index]);
    what = dir + ":" + std::to_string(index) + " (\"" + ds.episodes[index].instruction + "\")";
  }
  const api::CaptionReply rep = c.caption(req);
  if (!rep.info.ok()) return report_error(rep.info, as_json);
  if (as_json) {
    json caps = json::array();
    for (const auto& cap : rep.captions) caps.push_back({{"text", cap.text}, {"log_prob", cap.log_prob}});
    std::printf("%s\n", json{{"episode", what}, {"info", info_json(rep.info)}, {"captions", caps}}.dump(2).c_str());
    return 0;
  }
  std::printf("caption of %s (beam %u):\n", what.c_str(), beam);
  for (const auto& cap : rep.captions) std::printf("  %8.3f  %s\n", cap.log_prob, cap.text.c_str());
  return 0;
}

int cmd_ingest(Client& c, const std::string& dataset_dir, bool frames, bool as_json) {
  const sim::Dataset ds = sim::load_dataset(dataset_dir);
  const auto statuses = c.status();
  const uint32_t shards = statuses.front().status.num_shards;
  // A request reaches only daemons already matched: wait for every shard before sending.
  CLASP_CHECK_CODE(c.wait_for_servers(shards, 10), ErrorCode::kIo, "only ", c.matched_servers(), " of ", shards,
                   " shard daemons are reachable");
  ProgressBar bar("ingest", ds.episodes.size());
  uint64_t ok = 0, failed = 0;
  for (size_t i = 0; i < ds.episodes.size(); ++i) {
    const api::IngestReply rep = c.ingest(to_ingest(ds.episodes[i], static_cast<uint32_t>(i % shards), frames));
    if (rep.info.ok() && rep.durable) {
      ++ok;
    } else {
      ++failed;
      std::fprintf(stderr, "episode %llu: %s: %s\n", static_cast<unsigned long long>(ds.episodes[i].id),
                   api::status_name(rep.info.status), rep.info.message.c_str());
    }
    bar.update(i + 1);
  }
  bar.finish();
  if (as_json)
    std::printf("%s\n", json{{"dataset", dataset_dir}, {"ingested", ok}, {"failed", failed}, {"shards", shards}}.dump(2).c_str());
  else
    std::printf("ingested %llu of %zu episodes into %u shard(s); %llu failed\n", static_cast<unsigned long long>(ok),
                ds.episodes.size(), shards, static_cast<unsigned long long>(failed));
  return failed ? 1 : 0;
}

int cmd_status(Client& c, bool as_json) {
  const auto replies = c.status();
  if (as_json) {
    json arr = json::array();
    for (const auto& r : replies) {
      const auto& s = r.status;
      arr.push_back({{"server_id", s.server_id}, {"shard", s.shard}, {"num_shards", s.num_shards},
                     {"model_version", s.model_version}, {"index_version", s.index_version},
                     {"index_size", s.index_size}, {"embed_dim", s.embed_dim}, {"feature_dim", s.feature_dim},
                     {"queue_depth", s.queue_depth}, {"queue_capacity", s.queue_capacity}, {"workers", s.workers},
                     {"served", s.served}, {"rejected_busy", s.rejected_busy}, {"failed", s.failed},
                     {"p50_us", s.p50_us}, {"p99_us", s.p99_us}, {"uptime_s", s.uptime_s}});
    }
    std::printf("%s\n", arr.dump(2).c_str());
    return 0;
  }
  for (const auto& r : replies) {
    const auto& s = r.status;
    std::printf("%s  shard %u/%u  model %s  index %s (%llu behaviours, D=%u, F=%u)\n", s.server_id.c_str(), s.shard,
                s.num_shards, s.model_version.c_str(), s.index_version.c_str(),
                static_cast<unsigned long long>(s.index_size), s.embed_dim, s.feature_dim);
    std::printf("    queue %u/%u  workers %u  served %llu  busy %llu  failed %llu  p50 %.0f us  p99 %.0f us  up %.0f s\n",
                s.queue_depth, s.queue_capacity, s.workers, static_cast<unsigned long long>(s.served),
                static_cast<unsigned long long>(s.rejected_busy), static_cast<unsigned long long>(s.failed), s.p50_us,
                s.p99_us, s.uptime_s);
  }
  return 0;
}

int cmd_eval(Client& c, const std::string& dataset_dir, const std::vector<uint32_t>& ks, const std::string& score,
             size_t limit, bool as_json) {
  const sim::Dataset ds = sim::load_dataset(dataset_dir);
  std::vector<EvalQuery> queries;
  for (const auto& e : ds.episodes) {
    if (limit && queries.size() >= limit) break;
    queries.push_back({e.instruction, e.label.key()});
  }
  // Warm up: discovery and the first-reply resend (G3) must not count as query latency.
  c.status();
  const EvalResult r = evaluate(c, queries, ks, score);
  if (as_json) {
    json j = to_json(r);
    j["dataset"] = dataset_dir;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("retrieval eval over %s (%llu text queries)\n%s", dataset_dir.c_str(),
                static_cast<unsigned long long>(r.queries), to_table(r).c_str());
  }
  return 0;
}

}  // namespace clasp::client
