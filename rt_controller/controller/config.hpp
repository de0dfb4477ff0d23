#pragma once
// ControllerConfig: everything fuzzyrl-controller is told, as a plain struct with
// defaults at the fields. A TOML file (config/controller/*.toml) fills it, command
// line flags override it.
//
// Thread contract: loaded once at start-up on the main thread; allocates and throws.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/dds_participant.hpp"

namespace fuzzyrl::controller {

// What starts a control cycle.
enum class Trigger {
  kTime,         // a cycle at each period deadline
  kObservation,  // a cycle as soon as an observation arrives (the watchdog still runs once per period)
};
// "time" / "observation"; nullopt for anything else.
std::optional<Trigger> trigger_from_name(const std::string& name);
const char* trigger_name(Trigger trigger);

struct ControllerConfig {
  std::string plant = "cartpole";       // a plant of policy::find_plant_spec()
  double rate_hz = 1000.0;              // controller cycle rate
  Trigger trigger = Trigger::kTime;
  int watchdog_periods = 50;            // observation older than this many periods: HOLD
  std::vector<double> safe_action;      // one per plant action; empty = all zero
  std::string policy_file;              // initial policy (JSON), optional
  int domain = dds::kDefaultDomain;     // DDS domain id
  int history = 0;                      // window depth in steps; 0 = the plant's (IB 30)
  bool publish_every_cycle = false;     // false: one action per new observation
  double bumpless_max_step = 0.0;       // > 0 enables the rate limit after a swap
  int bumpless_actions = 0;             // actions after a swap that are rate limited
  // Real-time thread.
  bool lock_memory = true;
  int priority = 0;                     // SCHED_FIFO priority, 0 = normal scheduling
  int cpu = -1;                         // pin the RT thread, -1 = no pinning
  int io_cpu = -1;                      // pin the DDS writer thread, -1 = no pinning
  std::string transport = "default";    // "default" (SHM + UDP), "shm" or "udp"
  bool action_reliable = true;          // reliable action writer (matches every reader)
  // DDS Security; unset: FUZZYRL_DDS_SECURITY (on unless "off"). Not a file key: one
  // switch for every process of a host. The bench sets it to compare both.
  std::optional<bool> dds_security;
  double status_rate_hz = 10.0;
  double seconds = 0.0;                 // > 0: stop after this long (tests, demos)
};

// A bad config file or value: the message names the file, the key and the reason.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads a TOML file; unknown keys are errors (a typo must not silently keep a default).
ControllerConfig load_config(const std::string& path);
// Parses TOML text; `source` names it in messages.
ControllerConfig parse_config(const std::string& text, const std::string& source);
// The trigger named `name`; throws ConfigError naming `source` and the key otherwise.
Trigger parse_trigger(const std::string& name, const std::string& source);
// Checks ranges and combinations; throws ConfigError naming the key.
void check_config(const ControllerConfig& config, const std::string& source);

}  // namespace fuzzyrl::controller
