#pragma once
// Creating DDS participants that stay on this host.
//
// Every participant the project creates goes through make_participant(): it loads
// the repository's localhost-only profile (shared memory + UDPv4 on 127.0.0.1), so
// no sample or discovery packet ever leaves the machine. FUZZYRL_DDS_PROFILE in the
// environment points at another profile file (it must define "localhost_only").
#include <memory>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace fuzzyrl::dds {

// Deletes the participant's entities and the participant itself (a process that
// exits with live participants can crash in Fast DDS and leave /dev/shm segments).
struct ParticipantDeleter {
  void operator()(eprosima::fastdds::dds::DomainParticipant* p) const;
};
using ParticipantPtr = std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, ParticipantDeleter>;

// The profile file in use: $FUZZYRL_DDS_PROFILE or the repository's default.
std::string profile_path();

// Which transports a participant uses; both are restricted to this host.
enum class Transport { kDefault, kShmOnly, kUdpOnly };

// Creates a participant on `domain_id` (0..232) with the localhost-only profile.
// Throws std::runtime_error naming the profile file or domain when that fails.
ParticipantPtr make_participant(int domain_id, const std::string& name,
                                Transport transport = Transport::kDefault);

// The domain every command and the controller use unless FUZZYRL_DOMAIN, --domain or
// a config file says otherwise: not 0, ROS 2's default, so that a host running ROS 2
// does not share its domain with fuzzyrl (90: below 101, so its ports, 7400 + 250 x 90
// and up, stay under Linux's ephemeral range).
inline constexpr int kDefaultDomain = 90;

// Domain id from $FUZZYRL_DOMAIN (tests give each process group its own), or `fallback`.
int domain_from_env(int fallback = kDefaultDomain);

}  // namespace fuzzyrl::dds
