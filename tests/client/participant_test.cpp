#include "idl/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <unistd.h>

#include <cstdlib>

#include <gtest/gtest.h>

#include "common/error.h"
#include "idl/endpoint.h"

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
