#include "idl/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <unistd.h>

#include <cstdlib>

#include <gtest/gtest.h>

#include "common/error.h"

namespace clasp::wire {
namespace {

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
