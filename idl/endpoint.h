// Request/reply over a pair of topics (rq/... and rr/...), Fast DDS 2.9 has no RPC codegen.
// A Replier takes requests and hands them to a handler that must only enqueue (gotcha G4); the
// reply goes out later from any thread with the request's sample identity as its related sample
// identity (how ROS 2 and the Fast DDS blackbox helpers correlate). A Requester writes requests and
// hands every reply to its handler; matching to the caller happens above (client/client.h), by the
// client id and request id the payload carries. Without content filters (G1) every requester sees
// every reply on the topic and must drop foreign ones.
#pragma once

#include <functional>
#include <memory>
#include <string>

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

  /// `handler` runs on a Fast DDS thread: it must not block.
  Replier(eprosima::fastdds::dds::DomainParticipant* p, eprosima::fastdds::dds::Publisher* pub,
          eprosima::fastdds::dds::Subscriber* sub, const char* request_topic, const char* reply_topic,
          Handler handler)
      : listener_([h = std::move(handler)](std::unique_ptr<Req> r, const eprosima::fastdds::dds::SampleInfo& info) {
          h(std::move(r), info.sample_identity);
        }),
        pub_(pub),
        sub_(sub) {
    namespace dds = eprosima::fastdds::dds;
    dds::Topic* rq = detail::make_topic(p, dds::TypeSupport(new ReqType()), request_topic);
    dds::Topic* rr = detail::make_topic(p, dds::TypeSupport(new RepType()), reply_topic);
    writer_ = pub->create_datawriter(rr, request_reply_writer_qos());
    CLASP_CHECK_CODE(writer_ != nullptr, ErrorCode::kInternal, "cannot create writer on ", reply_topic);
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
    if (writer_) {
      writer_->wait_for_acknowledgments({linger_ms / 1000, static_cast<uint32_t>(linger_ms % 1000) * 1000000u});
      pub_->delete_datawriter(writer_);
      writer_ = nullptr;
    }
  }

  /// Writes `rep` as the answer to the request with identity `related`; false if the write failed.
  bool reply(Rep& rep, const SampleIdentity& related) {
    if (!writer_) return false;
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity(related);
    return writer_->write(&rep, params);
  }

  /// Number of requesters whose reply readers matched our reply writer.
  size_t matched_requesters() const {
    // get_matched_subscriptions() is RETCODE_UNSUPPORTED in 2.9; the matched status has the count.
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    if (!writer_ || writer_->get_publication_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      return 0;
    return static_cast<size_t>(st.current_count);
  }

 private:
  detail::TakeListener<Req> listener_;  // declared before the entities that use it (G2)
  eprosima::fastdds::dds::Publisher* pub_;
  eprosima::fastdds::dds::Subscriber* sub_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

/// Client side of one service: writes Req on `request_topic`, reads Rep on `reply_topic`.
template <typename Req, typename ReqType, typename Rep, typename RepType>
class Requester {
 public:
  /// Called on a Fast DDS thread for every reply (also other clients'); must not block.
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
