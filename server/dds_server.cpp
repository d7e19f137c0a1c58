#include "server/dds_server.h"

#include <chrono>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <spdlog/spdlog.h>

#include "CaptionPubSubTypes.h"
#include "IngestPubSubTypes.h"
#include "RetrievalPubSubTypes.h"
#include "StatusPubSubTypes.h"
#include "idl/convert.h"
#include "idl/endpoint.h"
#include "idl/participant.h"

namespace clasp::server {

namespace dds = eprosima::fastdds::dds;
namespace cw = clasp_wire;
using wire::SampleIdentity;
using Clock = std::chrono::steady_clock;

using RetrieveReplier = wire::Replier<cw::RetrieveRequest, cw::RetrieveRequestPubSubType, cw::RetrieveReply,
                                      cw::RetrieveReplyPubSubType>;
using CaptionReplier = wire::Replier<cw::CaptionRequest, cw::CaptionRequestPubSubType, cw::CaptionReply,
                                     cw::CaptionReplyPubSubType>;
using IngestReplier = wire::Replier<cw::IngestRequest, cw::IngestRequestPubSubType, cw::IngestReply,
                                    cw::IngestReplyPubSubType>;
using StatusReplier = wire::Replier<cw::StatusRequest, cw::StatusRequestPubSubType, cw::StatusReply,
                                    cw::StatusReplyPubSubType>;

using Job = std::function<void()>;

struct DdsServer::Impl {
  Impl(DdsServer& owner) : self(owner), work(owner.options_.queue_capacity), control(4 * owner.options_.queue_capacity + 64) {}

  DdsServer& self;
  WorkQueue<Job> work;
  WorkQueue<Job> control;  // busy replies and status: never behind the workers
  std::vector<std::thread> workers;
  std::thread control_thread;
  std::thread health_thread;
  std::mutex health_mu;
  std::condition_variable health_cv;
  bool stopping = false;

  std::atomic<uint64_t> served{0}, rejected_busy{0}, failed{0}, dropped{0};
  LatencyStats latency;

  // Ingest de-duplication: a client resends a request that got no reply (G3); a resent ingest must
  // not add the behaviour twice. Key = client_id + '/' + request_id; value = the reply once sent.
  std::mutex dedup_mu;
  std::unordered_map<std::string, std::shared_ptr<cw::IngestReply>> dedup;
  std::deque<std::string> dedup_order;
  static constexpr size_t kDedupWindow = 8192;

  wire::ParticipantPtr participant;
  dds::Publisher* pub = nullptr;  // health
  std::vector<dds::Publisher*> lane_pubs;  // replies, one publisher per reply lane
  dds::Subscriber* sub = nullptr;
  std::unique_ptr<RetrieveReplier> retrieve;
  std::unique_ptr<CaptionReplier> caption;
  std::unique_ptr<IngestReplier> ingest;
  std::unique_ptr<StatusReplier> status;
  dds::DataWriter* health_writer = nullptr;

  template <typename Rep, typename Req>
  static void stamp(Rep& rep, const Req& req) {
    rep.header().client_id(req.header().client_id());
    rep.header().request_id(req.header().request_id());
  }

  // Queues `compute` for a worker, or answers busy on the control lane when the queue is full.
  template <typename Req, typename Rep, typename ReplierT, typename Compute>
  void dispatch(std::shared_ptr<Req> req, const SampleIdentity& id, ReplierT& replier, Compute compute,
                std::function<void(const Rep&)> on_sent = {}) {
    const auto received = Clock::now();
    Job job = [this, req, id, &replier, compute, received, on_sent] {
      Rep rep;
      const uint32_t deadline_ms = req->header().deadline_ms();
      const auto waited = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - received).count();
      if (deadline_ms != 0 && waited > static_cast<int64_t>(deadline_ms)) {
        wire::to_wire(self.service_.error_info(api::Status::kBusy,
                                               "busy: request waited " + std::to_string(waited) +
                                                   " ms in the queue, past its deadline"),
                      rep.header());
        rejected_busy++;
      } else {
        auto reply = compute(*req);
        wire::to_wire(reply, rep);
        latency.record(reply.info.service_us);
        if (reply.info.ok()) served++; else failed++;
      }
      stamp(rep, *req);
      if (on_sent) on_sent(rep);
      if (!replier.reply(rep, id)) {
        dropped++;
        spdlog::warn("reply write failed for request {} of {}", req->header().request_id(), req->header().client_id());
      }
    };
    if (work.try_push(job)) return;
    rejected_busy++;
    Job busy = [this, req, id, &replier, on_sent] {
      Rep rep;
      wire::to_wire(self.service_.error_info(api::Status::kBusy,
                                             stopping_now() ? "busy: the server is shutting down"
                                                            : "busy: the work queue is full (" +
                                                                  std::to_string(work.capacity()) + "); retry later"),
                    rep.header());
      stamp(rep, *req);
      if (on_sent) on_sent(rep);
      if (!replier.reply(rep, id)) dropped++;
    };
    if (!control.try_push(busy)) {
      dropped++;
      spdlog::error("overloaded beyond the control lane: request {} of {} not answered",
                    req->header().request_id(), req->header().client_id());
    }
  }

  bool stopping_now() {
    std::lock_guard lock(health_mu);
    return stopping;
  }

  void on_ingest(std::unique_ptr<cw::IngestRequest> r, const SampleIdentity& id) {
    const auto& opts = self.service_.options();
    if (r->shard() != opts.shard) return;  // another daemon's shard: not ours to answer
    std::shared_ptr<cw::IngestRequest> req(std::move(r));
    const std::string key = req->header().client_id() + "/" + std::to_string(req->header().request_id());
    {
      std::lock_guard lock(dedup_mu);
      auto it = dedup.find(key);
      if (it != dedup.end()) {
        if (it->second) {  // already answered: answer again from the cache
          auto cached = it->second;
          Job again = [this, cached, id] { ingest->reply(*cached, id); };
          control.try_push(again);
        }
        return;  // still in flight: its reply is on the way
      }
      dedup.emplace(key, nullptr);
      dedup_order.push_back(key);
      while (dedup_order.size() > kDedupWindow) {
        dedup.erase(dedup_order.front());
        dedup_order.pop_front();
      }
    }
    dispatch<cw::IngestRequest, cw::IngestReply>(
        req, id, *ingest, [this](const cw::IngestRequest& q) { return self.service_.ingest(wire::from_wire(q)); },
        [this, key](const cw::IngestReply& rep) {
          std::lock_guard lock(dedup_mu);
          auto it = dedup.find(key);
          if (it == dedup.end()) return;
          if (rep.header().status() == cw::STATUS_BUSY) dedup.erase(it);  // a retry must be served anew
          else it->second = std::make_shared<cw::IngestReply>(rep);
        });
  }

  void on_caption(std::unique_ptr<cw::CaptionRequest> r, const SampleIdentity& id) {
    const auto& opts = self.service_.options();
    // One answer per caption request across shards: by id, the owning shard; otherwise shard 0.
    const bool by_id = r->behaviour().steps() == 0;
    const uint32_t owner = by_id ? static_cast<uint32_t>(r->behaviour_id() % opts.num_shards) : 0;
    if (owner != opts.shard) return;
    dispatch<cw::CaptionRequest, cw::CaptionReply>(
        std::shared_ptr<cw::CaptionRequest>(std::move(r)), id, *caption,
        [this](const cw::CaptionRequest& q) { return self.service_.caption(wire::from_wire(q)); });
  }

  void on_status(std::unique_ptr<cw::StatusRequest> r, const SampleIdentity& id) {
    std::shared_ptr<cw::StatusRequest> req(std::move(r));
    Job job = [this, req, id] {
      cw::StatusReply rep;
      api::StatusReply reply;
      reply.status = self.status();
      reply.info = self.service_.error_info(api::Status::kOk, "");
      wire::to_wire(reply, rep);
      stamp(rep, *req);
      if (!status->reply(rep, id)) dropped++;
    };
    if (!control.try_push(job)) dropped++;
  }

  void health_loop(double period_s) {
    std::unique_lock lock(health_mu);
    while (!stopping) {
      lock.unlock();
      cw::ServerStatus s;
      wire::to_wire(self.status(), s);
      health_writer->write(&s);
      lock.lock();
      health_cv.wait_for(lock, std::chrono::duration<double>(period_s), [&] { return stopping; });
    }
  }
};

DdsServer::DdsServer(Service& service, DdsServerOptions options) : service_(service), options_(std::move(options)) {
  CLASP_CHECK(options_.workers >= 1 && options_.workers <= 256, "workers must be in 1..256");
  domain_ = wire::resolve_domain(options_.domain);
  const std::string profile = wire::resolve_profile(options_.profile);
  impl_ = std::make_unique<Impl>(*this);
  Impl& m = *impl_;
  m.participant = wire::create_participant(domain_, profile, "clasp-server/" + service_.options().server_id);
  m.pub = m.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  m.sub = m.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  CLASP_CHECK_CODE(m.pub && m.sub, ErrorCode::kInternal, "cannot create DDS publisher/subscriber");
  m.lane_pubs = wire::create_lane_publishers(m.participant.get(), options_.reply_lanes);

  // Workers first, so no request can be queued without someone to serve it.
  for (uint32_t i = 0; i < options_.workers; ++i)
    m.workers.emplace_back([&m] {
      while (auto job = m.work.pop()) (*job)();
    });
  m.control_thread = std::thread([&m] {
    while (auto job = m.control.pop()) (*job)();
  });

  m.retrieve = std::make_unique<RetrieveReplier>(
      m.participant.get(), m.lane_pubs, m.sub, wire::kRetrieveRequestTopic, wire::kRetrieveReplyTopic,
      [&m](std::unique_ptr<cw::RetrieveRequest> r, const SampleIdentity& id) {
        m.dispatch<cw::RetrieveRequest, cw::RetrieveReply>(
            std::shared_ptr<cw::RetrieveRequest>(std::move(r)), id, *m.retrieve,
            [&m](const cw::RetrieveRequest& q) { return m.self.service_.retrieve(wire::from_wire(q)); });
      });
  m.caption = std::make_unique<CaptionReplier>(
      m.participant.get(), m.lane_pubs, m.sub, wire::kCaptionRequestTopic, wire::kCaptionReplyTopic,
      [&m](std::unique_ptr<cw::CaptionRequest> r, const SampleIdentity& id) { m.on_caption(std::move(r), id); });
  m.ingest = std::make_unique<IngestReplier>(
      m.participant.get(), m.lane_pubs, m.sub, wire::kIngestRequestTopic, wire::kIngestReplyTopic,
      [&m](std::unique_ptr<cw::IngestRequest> r, const SampleIdentity& id) { m.on_ingest(std::move(r), id); });
  m.status = std::make_unique<StatusReplier>(
      m.participant.get(), m.lane_pubs, m.sub, wire::kStatusRequestTopic, wire::kStatusReplyTopic,
      [&m](std::unique_ptr<cw::StatusRequest> r, const SampleIdentity& id) { m.on_status(std::move(r), id); });

  if (options_.health_period_s > 0) {
    dds::Topic* t = wire::detail::make_topic(m.participant.get(), dds::TypeSupport(new cw::ServerStatusPubSubType()),
                                             wire::kHealthTopic);
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;  // a late subscriber gets the latest
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    m.health_writer = m.pub->create_datawriter(t, q);
    CLASP_CHECK_CODE(m.health_writer, ErrorCode::kInternal, "cannot create the health writer");
    m.health_thread = std::thread([&m, p = options_.health_period_s] { m.health_loop(p); });
  }
  spdlog::info("serving on DDS domain {} ({}), shard {}/{}, {} workers, queue {}, {} reply lanes", domain_,
               profile.empty() ? "built-in loopback transports" : profile, service_.options().shard,
               service_.options().num_shards, options_.workers, options_.queue_capacity, options_.reply_lanes);
}

DdsServer::~DdsServer() { stop(); }

void DdsServer::stop() {
  if (!impl_) return;
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.health_mu);
    m.stopping = true;
  }
  m.health_cv.notify_all();
  // 1. New requests now get "busy: shutting down" (the queue refuses them); queued work finishes.
  m.work.close();
  for (auto& t : m.workers) t.join();
  // 2. Stop taking requests, answer what reached the control lane, then flush the index log.
  if (m.retrieve) m.retrieve->close_requests();
  if (m.caption) m.caption->close_requests();
  if (m.ingest) m.ingest->close_requests();
  if (m.status) m.status->close_requests();
  m.control.close();
  if (m.control_thread.joinable()) m.control_thread.join();
  if (m.health_thread.joinable()) m.health_thread.join();
  try {
    service_.flush();
  } catch (const std::exception& e) {
    spdlog::error("flush at shutdown failed: {}", e.what());
  }
  // 3. Entities before listeners (G2): the repliers own their listeners and delete their entities.
  m.retrieve.reset();
  m.caption.reset();
  m.ingest.reset();
  m.status.reset();
  if (m.health_writer) m.pub->delete_datawriter(m.health_writer);
  m.participant.reset();
  spdlog::info("stopped: served {}, failed {}, busy {}, dropped {}", m.served.load(), m.failed.load(),
               m.rejected_busy.load(), m.dropped.load());
  impl_.reset();
}

api::ServerStatus DdsServer::status() const {
  api::ServerStatus s = service_.status();
  if (!impl_) return s;
  s.queue_depth = static_cast<uint32_t>(impl_->work.size());
  s.queue_capacity = static_cast<uint32_t>(impl_->work.capacity());
  s.workers = options_.workers;
  s.served = impl_->served.load();
  s.rejected_busy = impl_->rejected_busy.load();
  s.failed = impl_->failed.load();
  s.p50_us = static_cast<float>(impl_->latency.quantile(0.5));
  s.p99_us = static_cast<float>(impl_->latency.quantile(0.99));
  return s;
}

}  // namespace clasp::server
