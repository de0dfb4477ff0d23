#pragma once
// Every DDS endpoint's QoS, by profile name: the profiles live in one file,
// config/dds/qos_profiles.xml ($FUZZYRL_DDS_QOS replaces it), which make_participant()
// loads; code names a profile and sets no reliability, durability or depth itself, so
// both ends of a topic agree and one edit changes a depth for every process.
//
// Thread contract: set-up time only (not real-time safe); any thread.
#include <string>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace fuzzyrl::dds {

// The profile names (config/dds/qos_profiles.xml says who uses each and why).
namespace qos {
inline constexpr const char* kPolicyWriter = "policy_writer";
inline constexpr const char* kPolicyReader = "policy_reader";
inline constexpr const char* kStatusWriter = "status_writer";
inline constexpr const char* kStatusReader = "status_reader";
inline constexpr const char* kStatusReaderBestEffort = "status_reader_best_effort";
inline constexpr const char* kObservationWriterLockstep = "observation_writer_lockstep";
inline constexpr const char* kObservationWriterRealtime = "observation_writer_realtime";
inline constexpr const char* kObservationReader = "observation_reader";
inline constexpr const char* kObservationRecorder = "observation_recorder";
inline constexpr const char* kActionWriterReliable = "action_writer_reliable";
inline constexpr const char* kActionWriterBestEffort = "action_writer_best_effort";
inline constexpr const char* kActionReader = "action_reader";
inline constexpr const char* kActionRecorder = "action_recorder";
inline constexpr const char* kPlantCommandWriter = "plant_command_writer";
inline constexpr const char* kPlantCommandReader = "plant_command_reader";
}  // namespace qos

// The QoS profile file in use: $FUZZYRL_DDS_QOS or the repository's default.
std::string qos_profile_path();

// Loads the QoS profile file (once per process; make_participant() calls it). Throws
// std::runtime_error naming the file when it cannot be loaded.
void load_qos_profiles();

// The QoS of the named profile, from `publisher` / `subscriber` (which fill in their
// defaults first). Throws std::runtime_error naming the profile and the file when the
// file has no such profile.
eprosima::fastdds::dds::DataWriterQos writer_qos(const eprosima::fastdds::dds::Publisher& publisher,
                                                 const std::string& profile);
eprosima::fastdds::dds::DataReaderQos reader_qos(const eprosima::fastdds::dds::Subscriber& subscriber,
                                                 const std::string& profile);

}  // namespace fuzzyrl::dds
