#include "idl/dds_participant.hpp"

#include "idl/dds_qos.hpp"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

namespace fuzzyrl::dds {

using eprosima::fastdds::dds::DomainParticipant;
using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastrtps::types::ReturnCode_t;

void ParticipantDeleter::operator()(DomainParticipant* p) const {
  if (p == nullptr) return;
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
}

std::string profile_path() {
  if (const char* env = std::getenv("FUZZYRL_DDS_PROFILE"); env != nullptr && *env != '\0') return env;
  return FUZZYRL_DEFAULT_DDS_PROFILE;
}

int domain_from_env(int fallback) {
  const char* env = std::getenv("FUZZYRL_DOMAIN");
  if (env == nullptr || *env == '\0') return fallback;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw std::runtime_error(std::string("FUZZYRL_DOMAIN must be an integer in 0..232, got '") + env + "'");
  }
  return static_cast<int>(v);
}

const char* role_name(Role role) {
  switch (role) {
    case Role::kController: return "controller";
    case Role::kPlant: return "plant";
    case Role::kTrainer: return "trainer";
    case Role::kHarness: return "harness";
    case Role::kBench: return "bench";
  }
  return "unknown";
}

bool security_from_env() {
  const char* env = std::getenv("FUZZYRL_DDS_SECURITY");
  if (env == nullptr || *env == '\0' || std::string(env) == "on") return true;
  if (std::string(env) == "off") return false;
  throw std::runtime_error(std::string("FUZZYRL_DDS_SECURITY must be 'on' or 'off', got '") + env + "'");
}

std::string security_dir() {
  if (const char* env = std::getenv("FUZZYRL_SECURITY_DIR"); env != nullptr && *env != '\0') return env;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state != nullptr && *state != '\0') {
    return std::string(state) + "/fuzzyrl/dds-security";
  }
  const char* home = std::getenv("HOME");
  return std::string(home != nullptr && *home != '\0' ? home : "/tmp") + "/.local/state/fuzzyrl/dds-security";
}

// Fast DDS keeps the profiles by name, so each file is loaded once.
void load_profile_file(const std::string& path, const std::string& hint) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  if (loaded.count(path) != 0) return;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot load the Fast DDS profile '" + path + "' (" + hint + ")");
  }
  loaded.insert(path);
}

namespace {


// The host's security profiles. Once per process, `tools/dds-security init` makes what
// is missing or outdated (it returns at once when all is there); without the script (a
// deployed controller) the material must be there already.
std::string security_profiles_file() {
  const std::string dir = security_dir();
  const std::string file = dir + "/profiles.xml";
  static std::once_flag once;
  static int init_status = 0;
  const std::string script = FUZZYRL_DDS_SECURITY_SCRIPT;
  std::call_once(once, [&] {
    if (!std::filesystem::exists(script)) return;
    const std::string cmd = "FUZZYRL_SECURITY_DIR='" + dir + "' '" + script + "' init";
    init_status = std::system(cmd.c_str());
  });
  if (init_status != 0 || !std::filesystem::exists(file)) {
    throw std::runtime_error("DDS security is on but '" + file + "' is missing and '" + script +
                             " init' could not make it (FUZZYRL_DDS_SECURITY=off turns security off)");
  }
  return file;
}

}  // namespace

ParticipantPtr make_participant(int domain_id, const std::string& name, Role role,
                                const ParticipantOptions& options) {
  if (domain_id < 0 || domain_id > 232) {
    throw std::runtime_error("DDS domain id must be in 0..232, got " + std::to_string(domain_id));
  }
  load_profile_file(profile_path(), "set FUZZYRL_DDS_PROFILE to a valid file");
  load_qos_profiles();
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("localhost_only", qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("profile '" + profile_path() + "' has no participant profile 'localhost_only'");
  }
  qos.name(name);
  const bool secure = options.security.value_or(security_from_env());
  if (secure) {
    // The security properties come from the role's profile; the transports stay those of
    // the localhost-only profile.
    const std::string file =
        options.security_profile_file.empty() ? security_profiles_file() : options.security_profile_file;
    const std::string profile =
        options.security_profile.empty() ? std::string("fuzzyrl_") + role_name(role) : options.security_profile;
    load_profile_file(file, "run tools/dds-security init, or FUZZYRL_DDS_SECURITY=off");
    DomainParticipantQos secure_qos;
    if (factory->get_participant_qos_from_profile(profile, secure_qos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("security profile file '" + file + "' has no participant profile '" + profile + "'");
    }
    qos.properties() = secure_qos.properties();
  }
  const Transport transport = options.transport;
  if (transport != Transport::kDefault) {
    // Same host-only restriction, one transport: used by benchmarks comparing them.
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    if (transport == Transport::kShmOnly) {
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      // Discovery still needs a locator: keep it on loopback UDP.
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      qos.transport().user_transports.push_back(udp);
    } else {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      qos.transport().user_transports.push_back(udp);
    }
  }
  DomainParticipant* p = factory->create_participant(domain_id, qos);
  if (p == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain_id) +
                             (secure ? std::string(" with the security identity of role '") + role_name(role) +
                                           "' (tools/dds-security show; FUZZYRL_DDS_SECURITY=off turns it off)"
                                     : std::string()));
  }
  return ParticipantPtr(p);
}

}  // namespace fuzzyrl::dds
