// The endpoint QoS profiles (config/dds/qos_profiles.xml, idl/dds_qos.hpp): every name
// the code picks exists with the kinds the DDS contract needs, the two ends of each
// topic match, and an unknown name is an error naming the profile and the file.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "idl/dds_participant.hpp"
#include "idl/dds_qos.hpp"

namespace fuzzyrl::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

constexpr int kDomain = 201;

class DdsQos : public ::testing::Test {
 protected:
  void SetUp() override {
    ParticipantOptions options;
    options.security = false;
    participant_ = make_participant(kDomain, "qos-test", Role::kBench, options);
    pub_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    ASSERT_NE(pub_, nullptr);
    ASSERT_NE(sub_, nullptr);
  }
  fdds::DataWriterQos w(const char* name) const { return writer_qos(*pub_, name); }
  fdds::DataReaderQos r(const char* name) const { return reader_qos(*sub_, name); }

  ParticipantPtr participant_;
  fdds::Publisher* pub_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
};

bool reliable(const fdds::DataWriterQos& q) { return q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS; }
bool reliable(const fdds::DataReaderQos& q) { return q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS; }
template <typename Q>
bool transient_local(const Q& q) {
  return q.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
}
template <typename Q>
int keep_last(const Q& q) {
  return q.history().kind == fdds::KEEP_LAST_HISTORY_QOS ? q.history().depth : -1;
}

TEST_F(DdsQos, PolicyProfilesAreReliableAndKeptForALateController) {
  EXPECT_TRUE(reliable(w(qos::kPolicyWriter)));
  EXPECT_TRUE(transient_local(w(qos::kPolicyWriter)));
  EXPECT_EQ(keep_last(w(qos::kPolicyWriter)), 1);
  EXPECT_TRUE(reliable(r(qos::kPolicyReader)));
  EXPECT_TRUE(transient_local(r(qos::kPolicyReader)));
  // The active and the shadow writer both offer their newest sample at a join.
  EXPECT_GE(keep_last(r(qos::kPolicyReader)), 2);
}

TEST_F(DdsQos, StatusAndPlantCommandsAreReliableObservationsAndActionsBestEffortInRealTime) {
  EXPECT_TRUE(reliable(w(qos::kStatusWriter)));
  EXPECT_TRUE(reliable(r(qos::kStatusReader)));
  EXPECT_FALSE(reliable(r(qos::kStatusReaderBestEffort)));
  EXPECT_TRUE(reliable(w(qos::kPlantCommandWriter)));
  EXPECT_TRUE(reliable(r(qos::kPlantCommandReader)));
  EXPECT_TRUE(reliable(w(qos::kObservationWriterLockstep)));
  EXPECT_FALSE(reliable(w(qos::kObservationWriterRealtime)));
  EXPECT_EQ(keep_last(w(qos::kObservationWriterRealtime)), 1);
  // The controller's reader takes only the newest observation, and matches both writers
  // (a best-effort reader matches reliable and best-effort writers).
  EXPECT_FALSE(reliable(r(qos::kObservationReader)));
  EXPECT_EQ(keep_last(r(qos::kObservationReader)), 1);
  EXPECT_FALSE(reliable(r(qos::kObservationRecorder)));
  EXPECT_GT(keep_last(r(qos::kObservationRecorder)), 1);
  EXPECT_TRUE(reliable(w(qos::kActionWriterReliable)));
  EXPECT_FALSE(reliable(w(qos::kActionWriterBestEffort)));
  EXPECT_FALSE(reliable(r(qos::kActionReader)));
  EXPECT_FALSE(reliable(r(qos::kActionRecorder)));
  for (const char* name : {qos::kStatusWriter, qos::kObservationWriterLockstep, qos::kActionWriterReliable,
                           qos::kActionWriterBestEffort, qos::kPlantCommandWriter}) {
    EXPECT_FALSE(transient_local(w(name))) << name;
    EXPECT_GE(keep_last(w(name)), 1) << name;
  }
}

TEST_F(DdsQos, AnUnknownProfileIsAnErrorNamingItAndTheFile) {
  try {
    (void)w("policy_writer_typo");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("policy_writer_typo"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("qos_profiles.xml"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)r(qos::kPolicyWriter), std::runtime_error) << "a writer profile is not a reader profile";
}

}  // namespace
}  // namespace fuzzyrl::dds
