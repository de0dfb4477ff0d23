#include "idl/dds_participant.hpp"

#include <cstdlib>
#include <mutex>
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

namespace {

// Loads the profile file once per process.
void load_profile_once() {
  static std::once_flag once;
  static std::string error;
  std::call_once(once, [] {
    const std::string path = profile_path();
    if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      error = "cannot load the Fast DDS profile '" + path + "' (set FUZZYRL_DDS_PROFILE to a valid file)";
    }
  });
  if (!error.empty()) throw std::runtime_error(error);
}

}  // namespace

ParticipantPtr make_participant(int domain_id, const std::string& name, Transport transport) {
  if (domain_id < 0 || domain_id > 232) {
    throw std::runtime_error("DDS domain id must be in 0..232, got " + std::to_string(domain_id));
  }
  load_profile_once();
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("localhost_only", qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("profile '" + profile_path() + "' has no participant profile 'localhost_only'");
  }
  qos.name(name);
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
    throw std::runtime_error("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain_id));
  }
  return ParticipantPtr(p);
}

}  // namespace fuzzyrl::dds
