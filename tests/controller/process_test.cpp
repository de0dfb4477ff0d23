// Integration: the real fuzzyrl-controller process over real Fast DDS. The test is
// the plant, the trainer and the monitor: it publishes observations and policies
// and reads actions and status. Own domain id per test, every wait bounded, the
// process killed at the end whatever happens.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/dds_qos.hpp"
#include "idl/dds_participant.hpp"
#include "idl/fuzzyrl.h"
#include "idl/fuzzyrlPubSubTypes.h"
#include "idl/topics.hpp"
#include "idl/policy_msg.hpp"
#include "tests/controller/test_util.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/wait.hpp"

namespace fuzzyrl::controller {
namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using eprosima::fastrtps::types::ReturnCode_t;

std::filesystem::path temp_dir(const std::string& name) { return test_support::process_temp_dir("controller_" + name); }

using Child = test_support::ChildProcess;
using test_support::wait_until;

// The test's side of the DDS contract.
struct TestPeer {
  fdds::TypeSupport obs_type{new msg::ObservationPubSubType()};
  fdds::TypeSupport action_type{new msg::ActionPubSubType()};
  fdds::TypeSupport policy_type{new msg::PolicyPubSubType()};
  fdds::TypeSupport status_type{new msg::ControllerStatusPubSubType()};
  dds::ParticipantPtr participant;
  fdds::DataWriter* obs_writer = nullptr;
  fdds::DataWriter* policy_writer = nullptr;
  fdds::DataReader* action_reader = nullptr;
  fdds::DataReader* status_reader = nullptr;

  explicit TestPeer(int domain) {
    participant = dds::make_participant(domain, "controller_process_test", dds::Role::kBench);
    auto* p = participant.get();
    for (auto* t : {&obs_type, &action_type, &policy_type, &status_type}) t->register_type(p);
    auto* obs_topic = p->create_topic(dds::observation_topic("cartpole"), obs_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* action_topic = p->create_topic(dds::action_topic("cartpole"), action_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* policy_topic = p->create_topic(dds::kPolicyTopic, policy_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* status_topic = p->create_topic(dds::kControllerStatusTopic, status_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    obs_writer = pub->create_datawriter(obs_topic, dds::writer_qos(*pub, dds::qos::kObservationWriterLockstep));
    policy_writer = pub->create_datawriter(policy_topic, dds::writer_qos(*pub, dds::qos::kPolicyWriter));
    // The test's probe, not a product endpoint: every action, reliably.
    fdds::DataReaderQos aq = fdds::DATAREADER_QOS_DEFAULT;
    aq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    aq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    action_reader = sub->create_datareader(action_topic, aq);
    status_reader = sub->create_datareader(status_topic, dds::reader_qos(*sub, dds::qos::kStatusReader));
  }

  bool matched() const {
    fdds::PublicationMatchedStatus ps;
    fdds::SubscriptionMatchedStatus ss;
    obs_writer->get_publication_matched_status(ps);
    if (ps.current_count == 0) return false;
    policy_writer->get_publication_matched_status(ps);
    if (ps.current_count == 0) return false;
    action_reader->get_subscription_matched_status(ss);
    if (ss.current_count == 0) return false;
    status_reader->get_subscription_matched_status(ss);
    return ss.current_count > 0;
  }

  void observe(std::uint64_t seq, std::uint32_t n_values = 4, double nan_at = -1) {
    const auto s = test::cartpole_obs(seq);
    msg::Observation m;
    m.plant(msg::kPlantCartpole);
    m.seq(seq);
    m.n_values(n_values);
    for (std::size_t i = 0; i < 4; ++i) m.values()[i] = s.values[i];
    if (nan_at >= 0) m.values()[static_cast<std::size_t>(nan_at)] = std::numeric_limits<double>::quiet_NaN();
    obs_writer->write(&m);
  }

  void publish(const policy::Policy& p) {
    auto m = dds::to_msg(p);
    policy_writer->write(&m);
  }

  std::vector<msg::Action> actions() {
    std::vector<msg::Action> out;
    msg::Action a;
    fdds::SampleInfo info;
    while (action_reader->take_next_sample(&a, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) out.push_back(a);
    }
    return out;
  }

  // The newest status sample seen so far (kept across calls).
  msg::ControllerStatus status;
  bool have_status = false;
  void poll_status() {
    msg::ControllerStatus s;
    fdds::SampleInfo info;
    while (status_reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        status = s;
        have_status = true;
      }
    }
  }
};

std::filesystem::path write_config(const std::filesystem::path& dir, const std::string& extra) {
  const auto path = dir / "controller.toml";
  std::ofstream out(path);
  out << "plant = \"cartpole\"\nrate_hz = 500.0\nwatchdog_periods = 25\nsafe_action = [0.0]\n"
         "lock_memory = false\npriority = 0\ncpu = -1\nstatus_rate_hz = 20.0\n"
      << extra;
  return path;
}

// Publishes observations from `first` until `done()` or the timeout, collecting actions.
bool drive_until(TestPeer& peer, std::uint64_t& seq, std::vector<msg::Action>& got,
                 const std::function<bool()>& done, milliseconds timeout) {
  return wait_until(
      [&] {
        peer.observe(++seq);
        std::this_thread::sleep_for(milliseconds(5));
        for (auto& a : peer.actions()) got.push_back(a);
        peer.poll_status();
        return done();
      },
      timeout);
}

TEST(ControllerProcess, ControlsSwapsRejectsHoldsAndStopsCleanly) {
  const int domain = 171;
  const auto dir = temp_dir("main");
  const auto config = write_config(dir, "");
  TestPeer peer(domain);
  // Published before the controller exists: transient local must deliver it.
  const auto p1 = test::random_cartpole(21, 1);
  peer.publish(p1);

  Child child({FUZZYRL_CONTROLLER_EXE, "--config", config.string(), "--domain", std::to_string(domain), "--seconds", "60"},
              dir / "stderr.txt");
  ASSERT_TRUE(child.started());
  ASSERT_TRUE(wait_until([&] { return peer.matched(); }, milliseconds(15000))) << child.stderr_text();

  // 1. Actions answer observations with the transient-local policy v1, exactly.
  std::uint64_t seq = 0;
  std::vector<msg::Action> got;
  const auto c1 = policy::CompiledPolicy::compile(p1, policy::cartpole_spec());
  ASSERT_TRUE(drive_until(peer, seq, got, [&] {
    int n = 0;
    for (const auto& a : got) n += a.policy_version() == 1 ? 1 : 0;
    return n >= 20;
  }, milliseconds(10000))) << child.stderr_text();
  for (const auto& a : got) {
    if (a.policy_version() != 1) continue;
    EXPECT_FALSE(a.hold());
    EXPECT_EQ(a.plant(), msg::kPlantCartpole);
    EXPECT_EQ(a.values()[0], test::expected_cartpole_action(c1, a.obs_seq())[0]) << "obs " << a.obs_seq();
  }

  // 2. Hostile policies are rejected with version and reason; v1 keeps running.
  auto wrong_plant = test::random_cartpole(22, 2);
  wrong_plant.plant = "ib";
  peer.publish(wrong_plant);
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.have_status && peer.status.last_rejected_version() == 2; },
                          milliseconds(10000)));
  EXPECT_NE(peer.status.last_rejection_reason().to_string().find("plant"), std::string::npos);
  auto nan_policy = test::random_cartpole(23, 3);
  nan_policy.rule_bases[0].alpha = std::numeric_limits<double>::quiet_NaN();
  peer.publish(nan_policy);
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.last_rejected_version() == 3; }, milliseconds(10000)));
  EXPECT_NE(peer.status.last_rejection_reason().to_string().find("alpha"), std::string::npos)
      << peer.status.last_rejection_reason().to_string();
  EXPECT_EQ(peer.status.active_version(), 1u);
  EXPECT_GE(peer.status.rejections(), 2u);

  // 3. A good newer policy is swapped in; older versions stay rejected.
  const auto p4 = test::random_cartpole(24, 4);
  peer.publish(p4);
  got.clear();
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return !got.empty() && got.back().policy_version() == 4; },
                          milliseconds(10000)));
  peer.publish(test::random_cartpole(25, 4));
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.last_rejected_version() == 4; }, milliseconds(10000)));
  EXPECT_NE(peer.status.last_rejection_reason().to_string().find("not newer"), std::string::npos);

  // 4. Wrong-size observations are counted and dropped; the loop keeps running.
  // (Paced: the controller's reader keeps only the newest sample.)
  ASSERT_TRUE(wait_until(
      [&] {
        peer.observe(++seq, 3);
        std::this_thread::sleep_for(milliseconds(5));
        peer.poll_status();
        return peer.status.rejected_observations() >= 3;
      },
      milliseconds(10000)));
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.state() == msg::RUNNING; }, milliseconds(10000)))
      << "the loop kept running";

  // 5. NaN observations are stale: HOLD with the safe action, then automatic resume.
  const auto holds_before = peer.status.hold_entries();
  ASSERT_TRUE(wait_until(
      [&] {
        peer.observe(++seq, 4, 1);
        std::this_thread::sleep_for(milliseconds(5));
        for (auto& a : peer.actions()) got.push_back(a);
        peer.poll_status();
        return peer.status.state() == msg::HOLD && peer.status.hold_entries() > holds_before;
      },
      milliseconds(10000)));
  EXPECT_GT(peer.status.invalid_observations(), 0u);
  bool saw_hold_action = false;
  for (const auto& a : got) saw_hold_action = saw_hold_action || (a.hold() && a.values()[0] == 0.0);
  EXPECT_TRUE(saw_hold_action);
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.state() == msg::RUNNING; }, milliseconds(10000)));
  EXPECT_GT(peer.status.cycles(), 0u);

  // 6. SIGTERM: clean stop, exit code 0.
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(milliseconds(10000)), 0) << child.stderr_text();
  const std::string log = child.stderr_text();
  EXPECT_NE(log.find("stopping on SIGTERM"), std::string::npos) << log;
  EXPECT_NE(log.find("SCHED_FIFO"), std::string::npos) << "RT settings are reported at start-up";
  std::filesystem::remove_all(dir);
}

// trigger = "observation" (here by the --trigger flag): exact actions, the new status
// counters, and HOLD by the watchdog timeout once observations stop.
TEST(ControllerProcess, ObservationTriggerAnswersExactlyAndHoldsWhenObservationsStop) {
  const int domain = 174;
  const auto dir = temp_dir("trigger");
  const auto config = write_config(dir, "");
  TestPeer peer(domain);
  const auto p1 = test::random_cartpole(31, 1);
  peer.publish(p1);
  Child child({FUZZYRL_CONTROLLER_EXE, "--config", config.string(), "--domain", std::to_string(domain), "--seconds",
               "60", "--trigger", "observation"},
              dir / "stderr.txt");
  ASSERT_TRUE(child.started());
  ASSERT_TRUE(wait_until([&] { return peer.matched(); }, milliseconds(15000))) << child.stderr_text();
  std::uint64_t seq = 0;
  std::vector<msg::Action> got;
  const auto c1 = policy::CompiledPolicy::compile(p1, policy::cartpole_spec());
  ASSERT_TRUE(drive_until(peer, seq, got, [&] {
    int n = 0;
    for (const auto& a : got) n += a.policy_version() == 1 ? 1 : 0;
    return n >= 20 && peer.have_status && peer.status.state() == msg::RUNNING;
  }, milliseconds(10000))) << child.stderr_text();
  for (const auto& a : got) {
    if (a.policy_version() != 1) continue;
    EXPECT_FALSE(a.hold());
    EXPECT_EQ(a.values()[0], test::expected_cartpole_action(c1, a.obs_seq())[0]) << "obs " << a.obs_seq();
  }
  EXPECT_EQ(peer.status.invalid_actions(), 0u);
  EXPECT_EQ(peer.status.actions_dropped(), 0u);
  // No more observations: only the timeout wakes the loop, and its watchdog holds.
  const auto holds_before = peer.status.hold_entries();
  ASSERT_TRUE(wait_until(
      [&] {
        peer.poll_status();
        return peer.status.state() == msg::HOLD && peer.status.hold_entries() > holds_before;
      },
      milliseconds(10000)))
      << child.stderr_text();
  got.clear();
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.state() == msg::RUNNING; }, milliseconds(10000)));
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(milliseconds(10000)), 0) << child.stderr_text();
  const std::string log = child.stderr_text();
  EXPECT_NE(log.find("trigger: observation"), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}

TEST(ControllerProcess, BadConfigurationExitsWithTheKeyNamed) {
  const auto dir = temp_dir("badcfg");
  {
    const auto config = write_config(dir, "rate_hz = \"fast\"\n");
    Child child({FUZZYRL_CONTROLLER_EXE, "--config", config.string(), "--domain", "172"}, dir / "e1.txt");
    ASSERT_TRUE(child.started());
    EXPECT_EQ(child.wait(milliseconds(10000)), 2);
    EXPECT_NE(child.stderr_text().find("rate_hz"), std::string::npos) << child.stderr_text();
  }
  {
    Child child({FUZZYRL_CONTROLLER_EXE, "--config", (dir / "missing.toml").string(), "--domain", "172"},
                dir / "e2.txt");
    EXPECT_EQ(child.wait(milliseconds(10000)), 2);
    EXPECT_NE(child.stderr_text().find("missing.toml: cannot open"), std::string::npos) << child.stderr_text();
  }
  {
    const auto config = write_config(dir, "");
    Child child({FUZZYRL_CONTROLLER_EXE, "--config", config.string(), "--policy", (dir / "nope.json").string(),
                 "--domain", "172"},
                dir / "e3.txt");
    EXPECT_EQ(child.wait(milliseconds(10000)), 2) << child.stderr_text();
    EXPECT_NE(child.stderr_text().find("nope.json"), std::string::npos) << child.stderr_text();
  }
  std::filesystem::remove_all(dir);
}

TEST(ControllerProcess, BoundedRunStopsByItself) {
  const auto dir = temp_dir("bounded");
  const auto config = write_config(dir, "");
  Child child({FUZZYRL_CONTROLLER_EXE, "--config", config.string(), "--domain", "173", "--seconds", "0.5"},
              dir / "e.txt");
  ASSERT_TRUE(child.started());
  EXPECT_EQ(child.wait(milliseconds(15000)), 0) << child.stderr_text();
  EXPECT_NE(child.stderr_text().find("stopping (--seconds)"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Publishes a first policy (version 1) from `peer`, starts the controller on `domain` and
// drives observations until the controller runs that policy. The caller ASSERTs on the
// result (its message holds the controller's log) and owns the process.
testing::AssertionResult start_running_v1(TestPeer& peer, int domain, const std::filesystem::path& dir,
                                          std::uint64_t seed, std::unique_ptr<Child>& child, std::uint64_t& seq,
                                          std::vector<msg::Action>& got) {
  const auto config = write_config(dir, "");
  peer.publish(test::random_cartpole(seed, 1));
  child = std::make_unique<Child>(std::vector<std::string>{FUZZYRL_CONTROLLER_EXE, "--config", config.string(),
                                                           "--domain", std::to_string(domain), "--seconds", "60"},
                                  dir / "stderr.txt");
  if (!child->started()) return testing::AssertionFailure() << "the controller did not start";
  if (!wait_until([&] { return peer.matched(); }, milliseconds(15000))) {
    return testing::AssertionFailure() << "no match within 15 s\n" << child->stderr_text();
  }
  if (!drive_until(peer, seq, got, [&] { return peer.have_status && peer.status.active_version() == 1; },
                   milliseconds(10000))) {
    return testing::AssertionFailure() << "version 1 not active within 10 s\n" << child->stderr_text();
  }
  return testing::AssertionSuccess();
}

// A participant that only writes policies: the legitimate trainer, or an intruder.
struct PolicyWriter {
  fdds::TypeSupport policy_type{new msg::PolicyPubSubType()};
  dds::ParticipantPtr participant;
  fdds::DataWriter* writer = nullptr;

  PolicyWriter(int domain, const std::string& name, dds::Role role, const dds::ParticipantOptions& options) {
    participant = dds::make_participant(domain, name, role, options);
    policy_type.register_type(participant.get());
    auto* topic = participant->create_topic(dds::kPolicyTopic, policy_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    // nullptr when the local permissions refuse the writer.
    auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    writer = pub->create_datawriter(topic, dds::writer_qos(*pub, dds::qos::kPolicyWriter));
  }
  void publish(const policy::Policy& p) {
    auto m = dds::to_msg(p);
    writer->write(&m);
  }
  int matched() const {
    fdds::PublicationMatchedStatus ps;
    writer->get_publication_matched_status(ps);
    return ps.current_count;
  }
};

// DDS Security: only the roles the permissions allow may swap the controller's policy.
// Three intruders publish valid, newer policies: a participant without security, an
// impostor that claims the trainer's name with a certificate of another CA, and the
// real plant identity with a permissions document it signed itself. The plant with its
// real permissions cannot even create a policy writer. The controller never runs their
// policies, its status shows no change, and the trainer's swap still goes through.
TEST(ControllerProcess, OnlyPermittedRolesCanSwapThePolicy) {
  if (!dds::security_from_env()) GTEST_SKIP() << "FUZZYRL_DDS_SECURITY=off";
  const int domain = 175;
  const auto dir = temp_dir("security");
  const auto intruder = dir / "intruder";
  const std::string make = std::string(FUZZYRL_SOURCE_DIR) + "/tools/dds-security intruder '" + intruder.string() + "'";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;
  TestPeer peer(domain);  // the bench role: plant and monitor
  std::unique_ptr<Child> controller;
  std::uint64_t seq = 0;
  std::vector<msg::Action> got;
  ASSERT_TRUE(start_running_v1(peer, domain, dir, 41, controller, seq, got));
  Child& child = *controller;
  const auto rejections_before = peer.status.rejections();

  // The plant's own permissions refuse it the policy topic at once.
  {
    PolicyWriter plant(domain, "intruder-plant", dds::Role::kPlant, {});
    EXPECT_EQ(plant.writer, nullptr) << "the plant role must not get a policy writer";
  }
  dds::ParticipantOptions unsecured;
  unsecured.security = false;
  dds::ParticipantOptions impostor;
  impostor.security_profile_file = (intruder / "profiles.xml").string();
  impostor.security_profile = "fuzzyrl_impostor";
  dds::ParticipantOptions forged = impostor;
  forged.security_profile = "fuzzyrl_forged_plant";
  std::vector<std::unique_ptr<PolicyWriter>> intruders;
  intruders.push_back(std::make_unique<PolicyWriter>(domain, "intruder-unsecured", dds::Role::kTrainer, unsecured));
  intruders.push_back(std::make_unique<PolicyWriter>(domain, "intruder-impostor", dds::Role::kTrainer, impostor));
  intruders.push_back(std::make_unique<PolicyWriter>(domain, "intruder-forged", dds::Role::kPlant, forged));
  std::uint64_t version = 2;
  for (auto& w : intruders) {
    ASSERT_NE(w->writer, nullptr) << "an intruder's own documents let it create the writer locally";
    w->publish(test::random_cartpole(42 + version, version));
    ++version;
  }
  // Long enough for discovery and the authentication handshakes to have failed or
  // succeeded (a legitimate participant matches within about a second here).
  const auto until = Clock::now() + milliseconds(4000);
  got.clear();
  drive_until(peer, seq, got, [&] { return Clock::now() >= until; }, milliseconds(6000));
  for (const auto& w : intruders) EXPECT_EQ(w->matched(), 0) << "an intruder matched the controller";
  EXPECT_EQ(peer.status.active_version(), 1u);
  EXPECT_EQ(peer.status.rejections(), rejections_before);
  EXPECT_EQ(peer.status.last_rejected_version(), 0u);
  ASSERT_FALSE(got.empty());
  for (const auto& a : got) {
    // Hold actions (the test's pacing may stall while intruders start) carry no version.
    EXPECT_TRUE(a.policy_version() == 1u || (a.hold() && a.policy_version() == 0u))
        << "an intruder's policy acted: version " << a.policy_version();
  }

  // The trainer's swap goes through.
  PolicyWriter trainer(domain, "trainer", dds::Role::kTrainer, {});
  ASSERT_NE(trainer.writer, nullptr);
  ASSERT_TRUE(wait_until([&] { return trainer.matched() > 0; }, milliseconds(15000)));
  trainer.publish(test::random_cartpole(50, version));
  got.clear();
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return !got.empty() && got.back().policy_version() == version; },
                          milliseconds(10000)))
      << child.stderr_text();
  EXPECT_EQ(peer.status.rejections(), rejections_before);
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(milliseconds(10000)), 0) << child.stderr_text();
  std::filesystem::remove_all(dir);
}

// The policy type's name with raw bytes for a payload: what a broken or hostile writer
// (one the permissions allow) can put on the wire.
class RawPolicyBytes : public msg::PolicyPubSubType {
 public:
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<const std::vector<unsigned char>*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
};

// Malformed policy samples (a bad encapsulation header, which made the generated code
// throw out of take_next_sample() and ended the process; a truncated message) are
// rejected with a reason; the controller keeps running its policy and swaps the next
// valid one in.
TEST(ControllerProcess, MalformedPolicySamplesAreRejectedAndTheControllerKeepsRunning) {
  const int domain = 176;
  const auto dir = temp_dir("malformed");
  TestPeer peer(domain);
  std::unique_ptr<Child> controller;
  std::uint64_t seq = 0;
  std::vector<msg::Action> got;
  ASSERT_TRUE(start_running_v1(peer, domain, dir, 61, controller, seq, got));
  Child& child = *controller;
  const auto rejections_before = peer.status.rejections();

  // Its own participant: the test peer has the real policy type under the same name.
  fdds::TypeSupport raw_type(new RawPolicyBytes());
  auto raw_participant = dds::make_participant(domain, "raw-policy-writer", dds::Role::kBench);
  ASSERT_EQ(raw_type.register_type(raw_participant.get()), ReturnCode_t::RETCODE_OK);
  auto* topic = raw_participant->create_topic(dds::kPolicyTopic, raw_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  auto* raw_pub = raw_participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* raw_writer = raw_pub->create_datawriter(topic, dds::writer_qos(*raw_pub, dds::qos::kPolicyWriter));
  ASSERT_NE(raw_writer, nullptr);
  ASSERT_TRUE(wait_until(
      [&] {
        fdds::PublicationMatchedStatus ps;
        raw_writer->get_publication_matched_status(ps);
        return ps.current_count > 0;
      },
      milliseconds(15000)));
  // 8 bytes with an encapsulation the CDR reader refuses (first byte 1).
  std::vector<unsigned char> bad_encapsulation = {0x01, 0x01, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04};
  // A valid message cut in half.
  auto m = dds::to_msg(test::random_cartpole(62, 5));
  msg::PolicyPubSubType real_type;
  eprosima::fastrtps::rtps::SerializedPayload_t full(real_type.getSerializedSizeProvider(&m)());
  ASSERT_TRUE(real_type.serialize(&m, &full));
  std::vector<unsigned char> truncated(full.data, full.data + full.length / 2);
  raw_writer->write(&bad_encapsulation);
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.rejections() >= rejections_before + 1; },
                          milliseconds(10000)))
      << child.stderr_text();
  raw_writer->write(&truncated);
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return peer.status.rejections() >= rejections_before + 2; },
                          milliseconds(10000)))
      << child.stderr_text();
  EXPECT_NE(peer.status.last_rejection_reason().to_string().find("malformed"), std::string::npos)
      << peer.status.last_rejection_reason().to_string();
  EXPECT_EQ(peer.status.active_version(), 1u);
  EXPECT_EQ(peer.status.state(), msg::RUNNING);

  // The next valid policy goes through.
  peer.publish(test::random_cartpole(63, 6));
  got.clear();
  ASSERT_TRUE(drive_until(peer, seq, got, [&] { return !got.empty() && got.back().policy_version() == 6; },
                          milliseconds(10000)))
      << child.stderr_text();
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(milliseconds(10000)), 0) << child.stderr_text();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fuzzyrl::controller
