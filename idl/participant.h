// The one way clasp processes join a DDS domain: shared memory plus UDP on 127.0.0.1 only (the
// recipe in the project notes on Fast DDS), never Fast DDS's built-in transports, which would
// multicast discovery off the machine. A profile XML may replace the transports (deploy/fastdds/),
// but a profile that enables the built-in transports is refused.
#pragma once

#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace clasp::wire {

/// Environment variable that sets the DDS domain id (0..230) for every clasp process.
inline constexpr const char* kDomainEnv = "CLASP_DDS_DOMAIN";
/// Environment variable naming a Fast DDS XML profile file (instead of the built-in loopback setup).
inline constexpr const char* kProfileEnv = "CLASP_DDS_PROFILE";
/// Participant profile name every clasp XML must define.
inline constexpr const char* kParticipantProfile = "clasp_participant";
inline constexpr int kDefaultDomain = 0;
inline constexpr int kMaxDomain = 230;  // UDP port 7400 + 250 * d must stay below 65536

/// Topic names, following the ROS 2 service convention (rq/<svc>Request, rr/<svc>Reply).
inline constexpr const char* kRetrieveRequestTopic = "rq/clasp/RetrieveRequest";
inline constexpr const char* kRetrieveReplyTopic = "rr/clasp/RetrieveReply";
inline constexpr const char* kCaptionRequestTopic = "rq/clasp/CaptionRequest";
inline constexpr const char* kCaptionReplyTopic = "rr/clasp/CaptionReply";
inline constexpr const char* kIngestRequestTopic = "rq/clasp/IngestRequest";
inline constexpr const char* kIngestReplyTopic = "rr/clasp/IngestReply";
inline constexpr const char* kStatusRequestTopic = "rq/clasp/StatusRequest";
inline constexpr const char* kStatusReplyTopic = "rr/clasp/StatusReply";
inline constexpr const char* kHealthTopic = "rt/clasp/health";

/// Domain id: `explicit_domain` if >= 0, else $CLASP_DDS_DOMAIN, else 0. Throws on out-of-range.
int resolve_domain(int explicit_domain);
/// Profile path: `explicit_profile` if non-empty, else $CLASP_DDS_PROFILE, else "" (built-in loopback).
std::string resolve_profile(const std::string& explicit_profile);

/// Deletes the participant and everything it contains.
struct ParticipantDeleter {
  void operator()(eprosima::fastdds::dds::DomainParticipant* p) const;
};
using ParticipantPtr = std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, ParticipantDeleter>;

/// Throws kInvalidArgument if `qos` would use Fast DDS's built-in transports (multicast discovery)
/// or has no user transport; `where` names the profile in the message.
void check_loopback_safe(const eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& where);

/// Creates a participant on `domain`: from the `clasp_participant` profile of `profile_xml` if
/// given, else the SHM + UDP-127.0.0.1 recipe built in code. Throws clasp::Error on failure or if
/// the profile would use the built-in (multicast) transports.
ParticipantPtr create_participant(int domain, const std::string& profile_xml, const std::string& name);

/// Request/reply writer QoS: RELIABLE, VOLATILE, KEEP_ALL with deep limits, 100 ms heartbeat
/// (gotcha G4), DYNAMIC_REUSABLE history memory (G6).
eprosima::fastdds::dds::DataWriterQos request_reply_writer_qos();
/// Matching reader QoS.
eprosima::fastdds::dds::DataReaderQos request_reply_reader_qos();

}  // namespace clasp::wire
