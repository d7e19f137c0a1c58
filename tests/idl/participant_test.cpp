#include "idl/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/utils/IPLocator.h>

#include <unistd.h>

#include <cstdlib>

#include <gtest/gtest.h>

#include "common/error.h"
#include "idl/endpoint.h"
#include "tests/server/dds_domain.h"

namespace clasp::wire {
namespace {

TEST(ReplyLanes, LaneIsAFixedHashOfTheClientIdInRange) {
  EXPECT_EQ(reply_lane("any client", 1), 0u);
  EXPECT_EQ(reply_lane("any client", 0), 0u);
  EXPECT_EQ(reply_partition(0, 1), "");  // one lane: the default partition
  EXPECT_EQ(reply_partition(3, 8), "clasp.reply.3");
  // Ids that differ in one character spread over the lanes too (no lockstep of sequential ids).
  std::vector<int> seen(8, 0);
  for (int i = 0; i < 400; ++i) {
    const std::string id = "bench-" + std::to_string(i) + "-client";
    const uint32_t lane = reply_lane(id, 8);
    ASSERT_LT(lane, 8u);
    EXPECT_EQ(reply_lane(id, 8), lane);
    ++seen[lane];
  }
  for (int n : seen) EXPECT_GT(n, 20) << "400 ids should spread over all 8 lanes";
}

TEST(Participant, DomainComesFromFlagThenEnvironment) {
  ::unsetenv(kDomainEnv);
  EXPECT_EQ(resolve_domain(-1), kDefaultDomain);
  EXPECT_EQ(resolve_domain(12), 12);
  ::setenv(kDomainEnv, "42", 1);
  EXPECT_EQ(resolve_domain(-1), 42);
  EXPECT_EQ(resolve_domain(7), 7);  // the flag wins
  ::setenv(kDomainEnv, "231", 1);
  EXPECT_THROW(resolve_domain(-1), Error);
  ::setenv(kDomainEnv, "4x", 1);
  EXPECT_THROW(resolve_domain(-1), Error);
  ::unsetenv(kDomainEnv);
  EXPECT_THROW(resolve_domain(500), Error);
}

TEST(Participant, ShippedLoopbackProfileLoads) {
  const std::string xml = std::string(CLASP_SOURCE_DIR) + "/deploy/fastdds/loopback.xml";
  auto p = create_participant(1 + ::getpid() % 230, xml, "participant-test");
  EXPECT_NE(p.get(), nullptr);
}

TEST(Participant, ProfileComesFromFlagThenEnvironment) {
  ::unsetenv(kProfileEnv);
  EXPECT_EQ(resolve_profile(""), "");
  EXPECT_EQ(resolve_profile("a.xml"), "a.xml");
  ::setenv(kProfileEnv, "env.xml", 1);
  EXPECT_EQ(resolve_profile(""), "env.xml");
  EXPECT_EQ(resolve_profile("a.xml"), "a.xml");  // the flag wins
  ::unsetenv(kProfileEnv);
}

TEST(Participant, BuiltInRecipeIsSharedMemoryAndUdpOnLoopback) {
  auto p = create_participant(clasp::testing::unique_domain(), "", "participant-recipe-test");
  ASSERT_NE(p.get(), nullptr);
  const auto qos = p->get_qos();
  EXPECT_EQ(qos.name().to_string(), "participant-recipe-test");
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  EXPECT_EQ(qos.transport().user_transports.size(), 2u);  // SHM + UDPv4
  const auto& unicast = qos.wire_protocol().builtin.metatrafficUnicastLocatorList;
  ASSERT_FALSE(unicast.empty());
  for (const auto& lo : unicast) EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(lo), "127.0.0.1");
  EXPECT_TRUE(qos.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_THROW(create_participant(kMaxDomain + 1, "", "x"), Error);
  EXPECT_THROW(create_participant(-1, "", "x"), Error);
}

TEST(Participant, RequestReplyQosIsReliableKeepAllVolatile) {
  namespace dds = eprosima::fastdds::dds;
  const dds::DataWriterQos w = request_reply_writer_qos();
  EXPECT_EQ(w.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(w.resource_limits().max_samples, 5000);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.seconds, 0);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.nanosec, 100000000u);
  EXPECT_EQ(w.endpoint().history_memory_policy, eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
  const dds::DataReaderQos r = request_reply_reader_qos();
  EXPECT_EQ(r.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(r.history().kind, dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(r.resource_limits().max_samples_per_instance, 5000);
  EXPECT_EQ(r.endpoint().history_memory_policy, eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
}

TEST(Participant, RefusesBuiltinTransportsWithoutCreatingAnything) {
  // Checked on a QoS only: this test must never start a participant with the default transports.
  eprosima::fastdds::dds::DomainParticipantQos qos = eprosima::fastdds::dds::PARTICIPANT_QOS_DEFAULT;
  qos.transport().use_builtin_transports = true;
  try {
    check_loopback_safe(qos, "test");
    ADD_FAILURE() << "built-in transports were accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("built-in transports"), std::string::npos) << e.what();
  }
  qos.transport().use_builtin_transports = false;
  EXPECT_THROW(check_loopback_safe(qos, "test"), Error);  // and no user transport either
  EXPECT_THROW(create_participant(1, "/nonexistent/profile.xml", "x"), Error);
}

}  // namespace
}  // namespace clasp::wire
