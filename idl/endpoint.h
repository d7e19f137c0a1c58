// Request/reply over a pair of topics (rq/... and rr/...), Fast DDS 2.9 has no RPC codegen.
// A Replier takes requests and hands them to a handler that must only enqueue (gotcha G4); the
// reply goes out later from any thread with the request's sample identity as its related sample
// identity (how ROS 2 and the Fast DDS blackbox helpers correlate). A Requester writes requests and
// hands every reply to its handler; matching to the caller happens above (client/client.h), by the
// client id and request id the payload carries.
//
// Reply lanes. Content filters need TypeObjects, which crash this Fast DDS build (G1), so without
// more every requester would receive (and deserialise, and drop) every client's replies: the
// fan-out grows with the square of the client count. Instead a replier writes replies through one
// writer per lane, each in its own DDS partition (reply_partition), and a client reads replies
// only in the partition of its lane, reply_lane(client_id): it receives its own replies and those
// of the few clients that hash to the same lane. Both sides must use the same lane count
// (api::kReplyLanes by default; 1 = one shared reply writer in the default partition, the fan-out
// of every reply to every client).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/rtps/common/WriteParams.h>

#include "common/error.h"
#include "idl/participant.h"

namespace clasp::wire {

using SampleIdentity = eprosima::fastrtps::rtps::SampleIdentity;

/// The lane of `client_id`'s replies among `lanes`: FNV-1a of the id, mixed (MurmurHash3's fmix32:
/// FNV-1a's low bits depend only on the low bits of each byte, so ids differing in one digit would
/// take lanes in lockstep), modulo the lane count. Part of the wire protocol: never change it.
inline uint32_t reply_lane(std::string_view client_id, uint32_t lanes) {
  uint32_t h = 2166136261u;
  for (const char c : client_id) h = (h ^ static_cast<uint8_t>(c)) * 16777619u;
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return lanes > 1 ? h % lanes : 0;
}

/// DDS partition of a lane ("clasp.reply.3"); "" (the default partition) with a single lane.
inline std::string reply_partition(uint32_t lane, uint32_t lanes) {
  return lanes > 1 ? "clasp.reply." + std::to_string(lane) : std::string();
}

/// Server side: one publisher per reply lane, publisher i in lane i's partition (owned by `p`).
inline std::vector<eprosima::fastdds::dds::Publisher*> create_lane_publishers(
    eprosima::fastdds::dds::DomainParticipant* p, uint32_t lanes) {
  namespace dds = eprosima::fastdds::dds;
  CLASP_CHECK(lanes >= 1 && lanes <= 256, "reply lanes must be in 1..256, got ", lanes);
  std::vector<dds::Publisher*> pubs;
  for (uint32_t i = 0; i < lanes; ++i) {
    dds::PublisherQos q = dds::PUBLISHER_QOS_DEFAULT;
    if (const auto part = reply_partition(i, lanes); !part.empty()) q.partition().push_back(part.c_str());
    pubs.push_back(p->create_publisher(q));
    CLASP_CHECK_CODE(pubs.back() != nullptr, ErrorCode::kInternal, "cannot create the publisher of reply lane ", i);
  }
  return pubs;
}

/// Client side: the subscriber for `client_id`'s replies, in its lane's partition (owned by `p`).
inline eprosima::fastdds::dds::Subscriber* create_lane_subscriber(eprosima::fastdds::dds::DomainParticipant* p,
                                                                  std::string_view client_id, uint32_t lanes) {
  namespace dds = eprosima::fastdds::dds;
  CLASP_CHECK(lanes >= 1 && lanes <= 256, "reply lanes must be in 1..256, got ", lanes);
  dds::SubscriberQos q = dds::SUBSCRIBER_QOS_DEFAULT;
  if (const auto part = reply_partition(reply_lane(client_id, lanes), lanes); !part.empty())
    q.partition().push_back(part.c_str());
  dds::Subscriber* s = p->create_subscriber(q);
  CLASP_CHECK_CODE(s != nullptr, ErrorCode::kInternal, "cannot create the reply subscriber");
  return s;
}

namespace detail {

/// Finds or creates `name` of the registered type `type`; topics are owned by the participant.
inline eprosima::fastdds::dds::Topic* make_topic(eprosima::fastdds::dds::DomainParticipant* p,
                                                 eprosima::fastdds::dds::TypeSupport type, const char* name) {
  namespace dds = eprosima::fastdds::dds;
  type.register_type(p);  // registering the same type again is harmless
  dds::Topic* t = p->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  CLASP_CHECK_CODE(t != nullptr, ErrorCode::kInternal, "cannot create DDS topic ", name);
  return t;
}

/// Reader listener that takes every valid sample into a fresh T and forwards it.
template <typename T>
class TakeListener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Handler = std::function<void(std::unique_ptr<T>, const eprosima::fastdds::dds::SampleInfo&)>;
  explicit TakeListener(Handler h) : handler_(std::move(h)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    for (;;) {
      auto sample = std::make_unique<T>();
      if (reader->take_next_sample(sample.get(), &info) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) break;
      if (info.valid_data) handler_(std::move(sample), info);
    }
  }

 private:
  Handler handler_;
};

}  // namespace detail

/// Server side of one service: reads Req on `request_topic`, writes Rep on `reply_topic`.
template <typename Req, typename ReqType, typename Rep, typename RepType>
class Replier {
 public:
  using Handler = std::function<void(std::unique_ptr<Req>, const SampleIdentity&)>;

  /// `handler` runs on a Fast DDS thread: it must not block. `lane_pubs` holds one publisher per
  /// reply lane, lane i in partition reply_partition(i, lanes) (see the file comment).
  Replier(eprosima::fastdds::dds::DomainParticipant* p, std::span<eprosima::fastdds::dds::Publisher* const> lane_pubs,
          eprosima::fastdds::dds::Subscriber* sub, const char* request_topic, const char* reply_topic,
          Handler handler)
      : listener_([h = std::move(handler)](std::unique_ptr<Req> r, const eprosima::fastdds::dds::SampleInfo& info) {
          h(std::move(r), info.sample_identity);
        }),
        pubs_(lane_pubs.begin(), lane_pubs.end()),
        sub_(sub) {
    namespace dds = eprosima::fastdds::dds;
    CLASP_CHECK(!pubs_.empty(), "replier on ", reply_topic, ": no reply lane");
    dds::Topic* rq = detail::make_topic(p, dds::TypeSupport(new ReqType()), request_topic);
    dds::Topic* rr = detail::make_topic(p, dds::TypeSupport(new RepType()), reply_topic);
    for (auto* pub : pubs_) {
      writers_.push_back(pub->create_datawriter(rr, request_reply_writer_qos()));
      CLASP_CHECK_CODE(writers_.back() != nullptr, ErrorCode::kInternal, "cannot create writer on ", reply_topic);
    }
    reader_ = sub->create_datareader(rq, request_reply_reader_qos(), &listener_);
    CLASP_CHECK_CODE(reader_ != nullptr, ErrorCode::kInternal, "cannot create reader on ", request_topic);
  }
  ~Replier() { close(); }
  Replier(const Replier&) = delete;
  Replier& operator=(const Replier&) = delete;

  /// Stops taking requests (the listener is detached first, G2). Idempotent.
  void close_requests() {
    if (reader_) {
      reader_->set_listener(nullptr);
      sub_->delete_datareader(reader_);
      reader_ = nullptr;
    }
  }
  /// Closes both sides; waits up to `linger_ms` for written replies to be acknowledged first.
  void close(int linger_ms = 1000) {
    close_requests();
    const auto linger = eprosima::fastrtps::Duration_t(linger_ms / 1000, static_cast<uint32_t>(linger_ms % 1000) * 1000000u);
    for (size_t i = 0; i < writers_.size(); ++i) writers_[i]->wait_for_acknowledgments(linger);
    for (size_t i = 0; i < writers_.size(); ++i) pubs_[i]->delete_datawriter(writers_[i]);
    writers_.clear();
  }

  /// Writes `rep` as the answer to the request with identity `related`, on the lane of the client
  /// the reply is addressed to (rep.header().client_id()); false if the write failed.
  bool reply(Rep& rep, const SampleIdentity& related) {
    if (writers_.empty()) return false;
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity(related);
    const uint32_t lane = reply_lane(rep.header().client_id(), static_cast<uint32_t>(writers_.size()));
    return writers_[lane]->write(&rep, params);
  }

  /// Number of requesters whose reply readers matched one of our reply writers.
  size_t matched_requesters() const {
    // get_matched_subscriptions() is RETCODE_UNSUPPORTED in 2.9; the matched status has the count.
    size_t n = 0;
    for (auto* w : writers_) {
      eprosima::fastdds::dds::PublicationMatchedStatus st;
      if (w->get_publication_matched_status(st) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        n += static_cast<size_t>(st.current_count);
    }
    return n;
  }

 private:
  detail::TakeListener<Req> listener_;  // declared before the entities that use it (G2)
  std::vector<eprosima::fastdds::dds::Publisher*> pubs_;  // one per lane
  eprosima::fastdds::dds::Subscriber* sub_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;  // writers_[i] in pubs_[i]
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

/// Client side of one service: writes Req on `request_topic`, reads Rep on `reply_topic`.
template <typename Req, typename ReqType, typename Rep, typename RepType>
class Requester {
 public:
  /// Called on a Fast DDS thread for every reply this requester's subscriber receives (its lane's:
  /// also other clients' of the same lane); must not block.
  using Handler = std::function<void(std::unique_ptr<Rep>, const SampleIdentity& related)>;

  Requester(eprosima::fastdds::dds::DomainParticipant* p, eprosima::fastdds::dds::Publisher* pub,
            eprosima::fastdds::dds::Subscriber* sub, const char* request_topic, const char* reply_topic,
            Handler handler)
      : listener_([h = std::move(handler)](std::unique_ptr<Rep> r, const eprosima::fastdds::dds::SampleInfo& info) {
          h(std::move(r), info.related_sample_identity);
        }),
        pub_(pub),
        sub_(sub) {
    namespace dds = eprosima::fastdds::dds;
    dds::Topic* rq = detail::make_topic(p, dds::TypeSupport(new ReqType()), request_topic);
    dds::Topic* rr = detail::make_topic(p, dds::TypeSupport(new RepType()), reply_topic);
    reader_ = sub->create_datareader(rr, request_reply_reader_qos(), &listener_);
    CLASP_CHECK_CODE(reader_ != nullptr, ErrorCode::kInternal, "cannot create reader on ", reply_topic);
    writer_ = pub->create_datawriter(rq, request_reply_writer_qos());
    CLASP_CHECK_CODE(writer_ != nullptr, ErrorCode::kInternal, "cannot create writer on ", request_topic);
  }
  ~Requester() { close(); }
  Requester(const Requester&) = delete;
  Requester& operator=(const Requester&) = delete;

  void close() {
    if (reader_) {
      reader_->set_listener(nullptr);
      sub_->delete_datareader(reader_);
      reader_ = nullptr;
    }
    if (writer_) {
      pub_->delete_datawriter(writer_);
      writer_ = nullptr;
    }
  }

  /// Writes `req`; on success stores the sample identity the middleware assigned in `*id`.
  bool send(Req& req, SampleIdentity* id = nullptr) {
    eprosima::fastrtps::rtps::WriteParams params;
    if (!writer_->write(&req, params)) return false;
    if (id) *id = params.sample_identity();
    return true;
  }

  /// Servers whose request reader matched our writer.
  size_t matched_servers() const {
    // get_matched_subscriptions() is RETCODE_UNSUPPORTED in 2.9; the matched status has the count.
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    if (writer_->get_publication_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return 0;
    return static_cast<size_t>(st.current_count);
  }
  /// Servers whose reply writer matched our reader.
  size_t matched_repliers() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus st;
    if (reader_->get_subscription_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return 0;
    return static_cast<size_t>(st.current_count);
  }

 private:
  detail::TakeListener<Rep> listener_;
  eprosima::fastdds::dds::Publisher* pub_;
  eprosima::fastdds::dds::Subscriber* sub_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace clasp::wire
