#include "client/client.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "CaptionPubSubTypes.h"
#include "IngestPubSubTypes.h"
#include "RetrievalPubSubTypes.h"
#include "StatusPubSubTypes.h"
#include "common/error.h"
#include "idl/convert.h"
#include "idl/endpoint.h"
#include "idl/participant.h"

namespace clasp::client {

namespace dds = eprosima::fastdds::dds;
namespace cw = clasp_wire;
using Clock = std::chrono::steady_clock;

std::vector<api::Hit> merge_top_k(const std::vector<std::vector<api::Hit>>& lists, size_t k) {
  std::vector<api::Hit> all;
  for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
  std::sort(all.begin(), all.end(), [](const api::Hit& a, const api::Hit& b) {
    return a.score > b.score || (a.score == b.score && a.id < b.id);
  });
  if (all.size() > k) all.resize(k);
  return all;
}

namespace {

// One service's requester plus the table of calls waiting for replies.
template <typename Req, typename ReqT, typename Rep, typename RepT>
class Calls {
 public:
  Calls(dds::DomainParticipant* p, dds::Publisher* pub, dds::Subscriber* sub, const char* rq, const char* rr,
        const std::string& client_id, std::atomic<uint64_t>& foreign)
      : client_id_(client_id),
        foreign_(foreign),
        requester_(p, pub, sub, rq, rr,
                   [this](std::unique_ptr<Rep> r, const wire::SampleIdentity&) { on_reply(std::move(r)); }) {}

  ~Calls() { requester_.close(); }

  bool matched(size_t n) const { return requester_.matched_servers() >= n && requester_.matched_repliers() >= n; }
  /// A daemon reads our requests but none of its reply writers matched our lane.
  bool replies_unreachable() const { return requester_.matched_servers() > 0 && requester_.matched_repliers() == 0; }
  size_t servers() const { return std::min(requester_.matched_servers(), requester_.matched_repliers()); }

  // Sends `req` under `id`, waits for `expected` replies (from distinct daemons) or the timeout.
  std::vector<std::unique_ptr<Rep>> call(Req& req, uint64_t id, size_t expected, const ClientOptions& o) {
    req.header().client_id(client_id_);
    req.header().request_id(id);
    req.header().deadline_ms(o.deadline_ms);
    std::unique_lock lock(mu_);
    waiting_[id];
    lock.unlock();
    CLASP_CHECK_CODE(requester_.send(req), ErrorCode::kIo, "request write failed (no reader acknowledged in time)");
    const auto t0 = Clock::now();
    const auto resend_at = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.resend_after_s));
    const auto give_up = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s));
    bool resent = false;
    lock.lock();
    for (;;) {
      auto& got = waiting_[id];
      if (got.size() >= expected) break;
      const auto now = Clock::now();
      if (now >= give_up) break;
      // G3 resend: only until this service has answered once (the loss happens while discovery
      // completes); resending later would only add load to a busy daemon.
      if (!resent && got.empty() && now >= resend_at && !answered_once_.load()) {
        resent = true;
        lock.unlock();
        requester_.send(req);
        lock.lock();
        continue;
      }
      cv_.wait_until(lock, resent || !got.empty() ? give_up : std::min(resend_at, give_up));
    }
    auto out = std::move(waiting_[id]);
    waiting_.erase(id);
    return out;
  }

 private:
  void on_reply(std::unique_ptr<Rep> r) {
    if (r->header().client_id() != client_id_) {
      foreign_++;
      return;
    }
    {
      std::lock_guard lock(mu_);
      auto it = waiting_.find(r->header().request_id());
      if (it == waiting_.end()) return;  // late or duplicate reply to a finished call
      for (const auto& have : it->second)
        if (have->header().server_id() == r->header().server_id()) return;  // resend duplicate
      it->second.push_back(std::move(r));
    }
    answered_once_ = true;
    cv_.notify_all();
  }

  const std::string client_id_;
  std::atomic<uint64_t>& foreign_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::unordered_map<uint64_t, std::vector<std::unique_ptr<Rep>>> waiting_;
  std::atomic<bool> answered_once_{false};
  wire::Requester<Req, ReqT, Rep, RepT> requester_;  // last: its listener must go first (G2)
};

std::string make_client_id() {
  char host[64] = {0};
  ::gethostname(host, sizeof(host) - 1);
  std::random_device rd;
  return std::string(host) + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000);
}

}  // namespace

struct Client::Impl {
  ClientOptions options;
  std::string client_id;
  int domain = 0;
  std::atomic<uint64_t> next_id{1};
  std::atomic<uint64_t> foreign{0};
  wire::ParticipantPtr participant;
  dds::Publisher* pub = nullptr;
  dds::Subscriber* sub = nullptr;
  std::unique_ptr<Calls<cw::RetrieveRequest, cw::RetrieveRequestPubSubType, cw::RetrieveReply, cw::RetrieveReplyPubSubType>>
      retrieve;
  std::unique_ptr<Calls<cw::CaptionRequest, cw::CaptionRequestPubSubType, cw::CaptionReply, cw::CaptionReplyPubSubType>>
      caption;
  std::unique_ptr<Calls<cw::IngestRequest, cw::IngestRequestPubSubType, cw::IngestReply, cw::IngestReplyPubSubType>>
      ingest;
  std::unique_ptr<Calls<cw::StatusRequest, cw::StatusRequestPubSubType, cw::StatusReply, cw::StatusReplyPubSubType>>
      status;

  template <typename C>
  void await_discovery(const C& calls) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(options.discovery_timeout_s));
    while (!calls.matched(1)) {
      CLASP_CHECK_CODE(Clock::now() < until || !calls.replies_unreachable(), ErrorCode::kIo,
                       "a clasp daemon on DDS domain ", domain, " reads requests but none of its reply writers "
                       "matched this client's reply lane: do both use the same reply_lanes (", options.reply_lanes, ")?");
      CLASP_CHECK_CODE(Clock::now() < until, ErrorCode::kIo, "no clasp daemon answered discovery on DDS domain ", domain,
                       " within ", options.discovery_timeout_s, " s (is clasp-server running with the same domain?)");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
};

Client::Client(ClientOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  CLASP_CHECK(m.options.timeout_s > 0 && m.options.resend_after_s > 0, "timeouts must be > 0");
  m.client_id = m.options.client_id.empty() ? make_client_id() : m.options.client_id;
  m.domain = wire::resolve_domain(m.options.domain);
  m.participant = wire::create_participant(m.domain, wire::resolve_profile(m.options.profile), "clasp-client/" + m.client_id);
  m.pub = m.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  m.sub = wire::create_lane_subscriber(m.participant.get(), m.client_id, m.options.reply_lanes);
  CLASP_CHECK_CODE(m.pub && m.sub, ErrorCode::kInternal, "cannot create DDS publisher/subscriber");
  auto* p = m.participant.get();
  m.retrieve = std::make_unique<decltype(m.retrieve)::element_type>(p, m.pub, m.sub, wire::kRetrieveRequestTopic,
                                                                    wire::kRetrieveReplyTopic, m.client_id, m.foreign);
  m.caption = std::make_unique<decltype(m.caption)::element_type>(p, m.pub, m.sub, wire::kCaptionRequestTopic,
                                                                  wire::kCaptionReplyTopic, m.client_id, m.foreign);
  m.ingest = std::make_unique<decltype(m.ingest)::element_type>(p, m.pub, m.sub, wire::kIngestRequestTopic,
                                                                wire::kIngestReplyTopic, m.client_id, m.foreign);
  m.status = std::make_unique<decltype(m.status)::element_type>(p, m.pub, m.sub, wire::kStatusRequestTopic,
                                                                wire::kStatusReplyTopic, m.client_id, m.foreign);
}

Client::~Client() {
  if (!impl_) return;
  impl_->retrieve.reset();
  impl_->caption.reset();
  impl_->ingest.reset();
  impl_->status.reset();
  impl_->participant.reset();
}

bool Client::wait_for_servers(size_t n, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  Impl& m = *impl_;
  while (!(m.retrieve->matched(n) && m.caption->matched(n) && m.ingest->matched(n) && m.status->matched(n))) {
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

size_t Client::matched_servers() const { return impl_->retrieve->servers(); }
const std::string& Client::client_id() const { return impl_->client_id; }
uint64_t Client::foreign_replies() const { return impl_->foreign.load(); }

api::RetrieveReply Client::retrieve(const api::RetrieveRequest& request) {
  Impl& m = *impl_;
  m.await_discovery(*m.retrieve);
  cw::RetrieveRequest req;
  wire::to_wire(request, req);
  size_t expected = m.retrieve->servers();
  auto replies = m.retrieve->call(req, m.next_id++, expected, m.options);
  CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "retrieve: no reply within ", m.options.timeout_s, " s");
  // Fewer daemons matched than the deployment has shards (discovery still running): wait for
  // the rest and ask again once, rather than merging a partial top-k.
  const size_t shards = replies.front()->header().num_shards();
  if (replies.size() < shards && wait_for_servers(shards, m.options.discovery_timeout_s)) {
    expected = m.retrieve->servers();
    replies = m.retrieve->call(req, m.next_id++, expected, m.options);
    CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "retrieve: no reply within ", m.options.timeout_s, " s");
  }
  api::RetrieveReply out;
  std::vector<std::vector<api::Hit>> lists;
  uint64_t slowest = 0;
  for (const auto& r : replies) {
    api::RetrieveReply one = wire::from_wire(*r);
    if (!one.info.ok()) return one;  // every shard validates alike: report the first error
    slowest = std::max(slowest, one.info.service_us);
    if (out.info.server_id.empty()) out.info = one.info;
    lists.push_back(std::move(one.hits));
  }
  out.hits = merge_top_k(lists, request.k);
  out.info.service_us = slowest;
  if (replies.size() > 1) {
    out.info.server_id = std::to_string(replies.size()) + " shards";
    out.info.shard = 0;
  }
  const size_t num_shards = out.info.num_shards;
  if (replies.size() < num_shards || replies.size() < expected)
    out.info.message = "partial: " + std::to_string(replies.size()) + " of " +
                       std::to_string(std::max<size_t>(num_shards, expected)) + " shards answered";
  return out;
}

api::CaptionReply Client::caption(const api::CaptionRequest& request) {
  Impl& m = *impl_;
  m.await_discovery(*m.caption);
  cw::CaptionRequest req;
  wire::to_wire(request, req);
  auto replies = m.caption->call(req, m.next_id++, 1, m.options);
  CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "caption: no reply within ", m.options.timeout_s, " s");
  return wire::from_wire(*replies.front());
}

api::IngestReply Client::ingest(const api::IngestRequest& request) {
  Impl& m = *impl_;
  m.await_discovery(*m.ingest);
  cw::IngestRequest req;
  wire::to_wire(request, req);
  auto replies = m.ingest->call(req, m.next_id++, 1, m.options);
  CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "ingest: no reply within ", m.options.timeout_s,
                   " s (is a daemon serving shard ", request.shard, "?)");
  return wire::from_wire(*replies.front());
}

std::vector<api::StatusReply> Client::status() {
  Impl& m = *impl_;
  m.await_discovery(*m.status);
  cw::StatusRequest req;
  size_t expected = m.status->servers();
  auto replies = m.status->call(req, m.next_id++, expected, m.options);
  CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "status: no reply within ", m.options.timeout_s, " s");
  const size_t shards = replies.front()->status().num_shards();
  if (replies.size() < shards && wait_for_servers(shards, m.options.discovery_timeout_s)) {
    expected = m.status->servers();
    replies = m.status->call(req, m.next_id++, expected, m.options);
    CLASP_CHECK_CODE(!replies.empty(), ErrorCode::kIo, "status: no reply within ", m.options.timeout_s, " s");
  }
  std::vector<api::StatusReply> out;
  for (const auto& r : replies) out.push_back(wire::from_wire(*r));
  std::sort(out.begin(), out.end(), [](const api::StatusReply& a, const api::StatusReply& b) {
    return std::tie(a.status.shard, a.status.server_id) < std::tie(b.status.shard, b.status.server_id);
  });
  return out;
}

}  // namespace clasp::client
