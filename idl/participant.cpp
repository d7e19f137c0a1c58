#include "idl/participant.h"

#include <cstdlib>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "common/error.h"

namespace clasp::wire {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

int resolve_domain(int explicit_domain) {
  int d = explicit_domain;
  if (d < 0) {
    const char* env = std::getenv(kDomainEnv);
    if (env && *env) {
      char* end = nullptr;
      const long v = std::strtol(env, &end, 10);
      CLASP_CHECK(end && *end == '\0', kDomainEnv, "='", env, "' is not an integer");
      d = static_cast<int>(v);
      CLASP_CHECK(v >= 0 && v <= kMaxDomain, kDomainEnv, "=", v, " is outside 0..", kMaxDomain);
    } else {
      d = kDefaultDomain;
    }
  }
  CLASP_CHECK(d >= 0 && d <= kMaxDomain, "DDS domain ", d, " is outside 0..", kMaxDomain);
  return d;
}

std::string resolve_profile(const std::string& explicit_profile) {
  if (!explicit_profile.empty()) return explicit_profile;
  const char* env = std::getenv(kProfileEnv);
  return env ? std::string(env) : std::string();
}

void ParticipantDeleter::operator()(dds::DomainParticipant* p) const {
  if (!p) return;
  // G2: entities go before their listeners; owners delete their entities before this runs, and
  // this catches anything left.
  p->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

namespace {

// The loopback recipe of the project notes on Fast DDS, step 5, built in code.
dds::DomainParticipantQos loopback_qos() {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(8u << 20);  // 8 MiB: 1 MiB samples need >= 2 MiB (notes, section 3)
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 32;  // up to 32 participants per domain on the host
  udp->sendBufferSize = udp->receiveBufferSize = 4u << 20;
  q.transport().user_transports = {shm, udp};
  Locator_t lo;
  lo.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(lo, "127.0.0.1");  // port 0: computed from domain and participant id
  q.wire_protocol().builtin.initialPeersList.push_back(lo);
  // A unicast metatraffic locator stops Fast DDS adding its default multicast locators.
  q.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(lo);
  return q;
}

std::once_flag g_env_once;

}  // namespace

void check_loopback_safe(const dds::DomainParticipantQos& qos, const std::string& where) {
  CLASP_CHECK(!qos.transport().use_builtin_transports, "profile '", where,
              "' enables Fast DDS's built-in transports (multicast discovery); clasp refuses them: set "
              "<useBuiltinTransports>false</useBuiltinTransports> and list user transports");
  CLASP_CHECK(!qos.transport().user_transports.empty(), "profile '", where, "' lists no user transports");
}

ParticipantPtr create_participant(int domain, const std::string& profile_xml, const std::string& name) {
  // G7: a DEFAULT_FASTRTPS_PROFILES.xml in the working directory would be loaded silently.
  std::call_once(g_env_once, [] { ::setenv("SKIP_DEFAULT_XML_FILE", "1", 0); });
  CLASP_CHECK(domain >= 0 && domain <= kMaxDomain, "DDS domain ", domain, " is outside 0..", kMaxDomain);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (profile_xml.empty()) {
    qos = loopback_qos();
  } else {
    CLASP_CHECK_CODE(factory->load_XML_profiles_file(profile_xml) == ReturnCode_t::RETCODE_OK,
                     ErrorCode::kNotFound, "cannot load Fast DDS profile file '", profile_xml, "'");
    CLASP_CHECK_CODE(factory->get_participant_qos_from_profile(kParticipantProfile, qos) == ReturnCode_t::RETCODE_OK,
                     ErrorCode::kInvalidArgument, "profile file '", profile_xml, "' has no participant profile '",
                     kParticipantProfile, "'");
  }
  check_loopback_safe(qos, profile_xml.empty() ? std::string("built-in loopback") : profile_xml);
  qos.name(name);
  dds::DomainParticipant* p = factory->create_participant(static_cast<dds::DomainId_t>(domain), qos);
  CLASP_CHECK_CODE(p != nullptr, ErrorCode::kInternal, "cannot create DDS participant on domain ", domain);
  return ParticipantPtr(p);
}

dds::DataWriterQos request_reply_writer_qos() {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = {5, 0};  // backpressure, then the write fails
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = 5000;
  q.resource_limits().max_samples = 5000;
  q.reliable_writer_qos().times.heartbeatPeriod = {0, 100000000};
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

dds::DataReaderQos request_reply_reader_qos() {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = 5000;
  q.resource_limits().max_samples = 5000;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

}  // namespace clasp::wire
