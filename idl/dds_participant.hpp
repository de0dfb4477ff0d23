#pragma once
// Creating DDS participants that stay on this host.
//
// Every participant the project creates goes through make_participant(): it loads
// the repository's localhost-only profile (shared memory + UDPv4 on 127.0.0.1), so
// no sample or discovery packet ever leaves the machine. FUZZYRL_DDS_PROFILE in the
// environment points at another profile file (it must define "localhost_only").
//
// DDS Security is on unless FUZZYRL_DDS_SECURITY=off: every participant authenticates
// with the identity of its role (a certificate of the host's own CA, PKI-DH), and the
// signed permissions say which role may write which topic (only the trainer, the
// harness and the bench the policy topic). tools/dds-security makes the material; the
// first secure participant of a process runs it when the material is missing.
#include <memory>
#include <optional>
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

// Loads a Fast DDS XML profile file, once per process and path; throws
// std::runtime_error naming the file and `hint` (what to do about it).
void load_profile_file(const std::string& path, const std::string& hint);

// Which transports a participant uses; both are restricted to this host.
enum class Transport { kDefault, kShmOnly, kUdpOnly };

// Who a participant is; the permissions grant each role its topics.
enum class Role { kController, kPlant, kTrainer, kHarness, kBench };
const char* role_name(Role role);

struct ParticipantOptions {
  Transport transport = Transport::kDefault;
  // Unset: security_from_env(). The bench sets it to compare both in one run.
  std::optional<bool> security;
  // A security profile other than the role's: its file and name (tests of intruders).
  std::string security_profile_file;
  std::string security_profile;
};

// Whether DDS Security is on: FUZZYRL_DDS_SECURITY unset or "on", or "off". Throws on
// any other value.
bool security_from_env();

// The folder of the security material: $FUZZYRL_SECURITY_DIR, else
// ${XDG_STATE_HOME:-$HOME/.local/state}/fuzzyrl/dds-security (never inside the repository).
std::string security_dir();

// Creates a participant on `domain_id` (0..232) with the localhost-only profile and, with
// security on, the security profile of `role`. Throws std::runtime_error naming the
// profile file, the domain or the security folder when that fails.
ParticipantPtr make_participant(int domain_id, const std::string& name, Role role,
                                const ParticipantOptions& options = {});

// The domain every command and the controller use unless FUZZYRL_DOMAIN, --domain or
// a config file says otherwise: not 0, ROS 2's default, so that a host running ROS 2
// does not share its domain with fuzzyrl (90: below 101, so its ports, 7400 + 250 x 90
// and up, stay under Linux's ephemeral range).
inline constexpr int kDefaultDomain = 90;

// Domain id from $FUZZYRL_DOMAIN (tests give each process group its own), or `fallback`.
int domain_from_env(int fallback = kDefaultDomain);

}  // namespace fuzzyrl::dds
