// The DDS foundation: generated types, localhost-only participants, topic names.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "idl/dds_participant.hpp"
#include "idl/fuzzyrlPubSubTypes.h"
#include "idl/plant_ids.hpp"
#include "idl/topics.hpp"

namespace fuzzyrl::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

// A domain of its own, so this test can run beside the integration tests.
constexpr int kDomain = 201;

// Without FUZZYRL_DOMAIN every command used domain 0, ROS 2's default.
TEST(Dds, TheDefaultDomainIsNotRos2sAndTheEnvironmentOverridesIt) {
  const char* saved = std::getenv("FUZZYRL_DOMAIN");
  const std::string keep = saved != nullptr ? saved : "";
  ::unsetenv("FUZZYRL_DOMAIN");
  EXPECT_EQ(domain_from_env(), kDefaultDomain);
  EXPECT_NE(kDefaultDomain, 0);
  ::setenv("FUZZYRL_DOMAIN", "17", 1);
  EXPECT_EQ(domain_from_env(), 17);
  ::setenv("FUZZYRL_DOMAIN", "999", 1);
  EXPECT_THROW(domain_from_env(), std::runtime_error);
  if (saved != nullptr) {
    ::setenv("FUZZYRL_DOMAIN", keep.c_str(), 1);
  } else {
    ::unsetenv("FUZZYRL_DOMAIN");
  }
}

TEST(Dds, TopicNamesFollowTheContract) {
  EXPECT_EQ(observation_topic("cartpole"), "fuzzyrl/cartpole/observation");
  EXPECT_EQ(action_topic("ib"), "fuzzyrl/ib/action");
  EXPECT_STREQ(kPolicyTopic, "fuzzyrl/policy");
  EXPECT_STREQ(kControllerStatusTopic, "fuzzyrl/controller/status");
}

// One plant id per plant for the plant nodes and the controller; a plant without one is
// refused (the plant node sent every plant but the IB as the cart-pole, the controller
// expected id 0 for it and dropped every observation).
TEST(Dds, EveryPlantHasItsOwnWireIdAndAnUnknownOneIsRefused) {
  EXPECT_EQ(fuzzyrl::dds::plant_wire_id("cartpole"), msg::kPlantCartpole);
  EXPECT_EQ(fuzzyrl::dds::plant_wire_id("ib"), msg::kPlantIb);
  EXPECT_NE(msg::kPlantCartpole, msg::kPlantIb);
  EXPECT_NE(msg::kPlantCartpole, 0U);
  EXPECT_NE(msg::kPlantIb, 0U);
  EXPECT_THROW(fuzzyrl::dds::plant_wire_id("acrobot"), std::invalid_argument);
  EXPECT_THROW(fuzzyrl::dds::plant_wire_id(""), std::invalid_argument);
}

TEST(Dds, ObservationAndActionArePlainTypes) {
  // Plain (fixed-size) types are what allows zero-copy loans on the hot path.
  msg::ObservationPubSubType obs;
  msg::ActionPubSubType act;
  EXPECT_TRUE(obs.is_plain());
  EXPECT_TRUE(act.is_plain());
}

TEST(Dds, RejectsDomainsOutsideTheComputablePortRange) {
  EXPECT_THROW(make_participant(233, "bad", Role::kBench), std::runtime_error);
  EXPECT_THROW(make_participant(-1, "bad", Role::kBench), std::runtime_error);
}

TEST(Dds, RejectsAMissingProfileFileByName) {
  // The profile is loaded once per process, so check the message in a child.
  EXPECT_EXIT(
      {
        setenv("FUZZYRL_DDS_PROFILE", "/nonexistent/profile.xml", 1);
        try {
          make_participant(kDomain, "x", Role::kBench);
        } catch (const std::runtime_error& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::_Exit(7);
        }
        std::_Exit(0);
      },
      testing::ExitedWithCode(7), "/nonexistent/profile.xml");
}

TEST(Dds, ParticipantUsesOnlyHostLocalTransports) {
  auto p = make_participant(kDomain, "transport-check", Role::kBench);
  const fdds::DomainParticipantQos qos = p->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_FALSE(qos.transport().user_transports.empty());
  // Every transport is shared memory or UDPv4 restricted to the loopback address.
  for (const auto& t : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) continue;
    auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t);
    ASSERT_NE(udp, nullptr) << "a transport that is neither SHM nor UDPv4";
    ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
    EXPECT_EQ(udp->interfaceWhiteList.front(), "127.0.0.1");
  }
}

TEST(Dds, SingleTransportVariantsStayOnThisHostToo) {
  for (Transport tr : {Transport::kShmOnly, Transport::kUdpOnly}) {
    ParticipantOptions options;
    options.transport = tr;
    auto p = make_participant(kDomain, "variant", Role::kBench, options);
    for (const auto& t : p->get_qos().transport().user_transports) {
      if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
        ASSERT_EQ(udp->interfaceWhiteList.size(), 1u);
        EXPECT_EQ(udp->interfaceWhiteList.front(), "127.0.0.1");
      }
    }
  }
}

TEST(Dds, ObservationRoundTripsBetweenTwoParticipants) {
  auto pub_part = make_participant(kDomain, "pub", Role::kBench);
  auto sub_part = make_participant(kDomain, "sub", Role::kBench);
  fdds::TypeSupport type_pub(new msg::ObservationPubSubType());
  fdds::TypeSupport type_sub(new msg::ObservationPubSubType());
  ASSERT_EQ(type_pub.register_type(pub_part.get()), ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(type_sub.register_type(sub_part.get()), ReturnCode_t::RETCODE_OK);
  const std::string name = observation_topic("cartpole");
  auto* t_pub = pub_part->create_topic(name, type_pub.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* t_sub = sub_part->create_topic(name, type_sub.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* writer = pub_part->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(t_pub, fdds::DATAWRITER_QOS_DEFAULT);
  auto* reader = sub_part->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(t_sub, fdds::DATAREADER_QOS_DEFAULT);
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(reader, nullptr);

  // Bounded wait for both directions to match (the first sample can be lost otherwise).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  fdds::PublicationMatchedStatus pm;
  fdds::SubscriptionMatchedStatus sm;
  while (std::chrono::steady_clock::now() < deadline) {
    writer->get_publication_matched_status(pm);
    reader->get_subscription_matched_status(sm);
    if (pm.current_count > 0 && sm.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(pm.current_count, 0) << "writer never matched the reader within 10 s";

  msg::Observation out;
  out.plant(msg::kPlantCartpole);
  out.seq(42);
  out.n_values(4);
  out.values()[0] = 3.14;
  out.values()[3] = -0.5;
  out.reward(-1.0);
  ASSERT_TRUE(writer->write(&out));

  msg::Observation in;
  fdds::SampleInfo info;
  bool got = false;
  while (!got && std::chrono::steady_clock::now() < deadline + std::chrono::seconds(5)) {
    if (reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000))) {
      got = reader->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK && info.valid_data;
    }
  }
  ASSERT_TRUE(got) << "no sample arrived";
  EXPECT_EQ(in.seq(), 42u);
  EXPECT_EQ(in.n_values(), 4u);
  EXPECT_DOUBLE_EQ(in.values()[0], 3.14);
  EXPECT_DOUBLE_EQ(in.values()[3], -0.5);
  EXPECT_DOUBLE_EQ(in.reward(), -1.0);
}

}  // namespace
}  // namespace fuzzyrl::dds
