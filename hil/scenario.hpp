#pragma once
// Scenario files (TOML, comments allowed): what `fuzzyrl hil run` runs. See
// hil/scenarios/*.toml for annotated examples. Keys:
//
//   name, plant (a plant of plants/registry.hpp: "cartpole", "ib", "mountaincar"),
//   mode ("lockstep"|"realtime"), period (plant step in s, real time), steps (per
//   episode), episodes, duration (s, 0 = none), seed,
//   policy (JSON policy file, relative to the scenario file), start_states (array of
//   full plant states, cycled per episode) or start_from ("DATA.csv:ROW"),
//   discovery_timeout (s), timeout (s, whole run bound), verify_lockstep (bool:
//   compare with the in-process rollout), compare_lockstep (bool: report each
//   episode's lockstep penalty/return/success, from the in-process rollout that
//   lockstep over DDS equals bit for bit, beside the run's own), episode_start
//   ("command": the runner sends a PlantCommand reset with the episode's start state
//   and seed at each episode start, one plant process for all episodes; "plant": the
//   plant node starts its episodes by itself. Default "command", except "plant" when
//   [faults.plant_restart] is set or a start state does not fit in a command (IB))
//   [ib]         setpoint, stationary
//   [controller] passed to fuzzyrl-controller's config file (plant and domain are set
//                by the runner), e.g. rate_hz, watchdog_periods, safe_action
//   [faults]     seed, delay, jitter; [faults.drop|duplicate|reorder|nan] rate,
//                from_step, until_step (reorder also: delay); [faults.stuck] from_step,
//                until_step; [faults.plant_restart] / [faults.controller_restart] at,
//                down (s after the run starts); [faults.invalid_policy] at, kind
//                ("nan_sigma" | "wrong_plant" | "old_version" | "unknown_input")
//   [shadow]     at (s after the plant started), policy (a candidate JSON file; default:
//                the scenario policy's rules as version + 1), promote (default true:
//                promote it when dds::ShadowGate passes it), cycles, seconds,
//                max_diff, max_p99, timeout (the gate's dds::ShadowCriteria). The report's
//                "shadow" section says what it showed and checks from the plant's
//                recording that its version never acted before the promotion.
//
// Unknown keys are errors (a typo must not silently keep a default).
//
// Thread contract: plain functions; allocate and throw.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/fault_injector.hpp"
#include "hil/plant_node.hpp"
#include "idl/shadow_gate.hpp"

namespace fuzzyrl::hil {

// The message names the file, the key and the reason: "FILE: faults.drop.rate: ...".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ProcessFault {
  bool enabled = false;
  double at_s = 0.0;    // after the plant started stepping
  double down_s = 0.5;  // how long it stays dead before the restart
};

struct InvalidPolicyFault {
  bool enabled = false;
  double at_s = 0.0;
  std::string kind = "nan_sigma";
};

struct ShadowPhase {
  bool enabled = false;
  double at_s = 0.5;
  std::string policy_path;  // absolute; empty: the scenario policy as the next version
  bool promote = true;
  dds::ShadowCriteria criteria;
};

struct Scenario {
  std::string source;  // the file
  std::string name = "scenario";
  PlantChoice plant;
  Mode mode = Mode::kLockstep;
  double period_s = 0.0;
  std::uint64_t steps = 100;
  std::uint64_t episodes = 1;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  std::string policy_path;  // absolute
  std::vector<std::vector<double>> start_states;
  std::string start_from;
  double discovery_timeout_s = 10.0;
  double timeout_s = 120.0;
  bool verify_lockstep = false;
  bool compare_lockstep = false;
  bool episodes_on_command = true;  // episode_start = "command"
  std::string controller_toml;  // the [controller] table, as TOML text
  double controller_rate_hz = 1000.0;
  int watchdog_periods = 50;
  FaultConfig faults;
  ProcessFault plant_restart;
  ProcessFault controller_restart;
  InvalidPolicyFault invalid_policy;
  ShadowPhase shadow;
};

Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& text, const std::string& source, const std::string& base_dir);

}  // namespace fuzzyrl::hil
