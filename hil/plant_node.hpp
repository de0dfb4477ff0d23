#pragma once
// The plant node (issue 8, "Plant nodes"): a plants/ Plant made to look like hardware
// on the network. It publishes observations on fuzzyrl/<plant>/observation through a
// FaultInjector, takes actions from fuzzyrl/<plant>/action, and obeys reset commands
// on fuzzyrl/<plant>/command.
//
// Modes:
//  - lockstep: publish observation k, step only when the action answering k
//    (Action::obs_seq == k) arrives; reliable observations, so the run is
//    deterministic and equals an in-process rollout with the same policy bit for bit.
//    An unanswered observation is published again after `resend_s` (a sample the
//    injector dropped would otherwise stall the loop); no answer for
//    `action_timeout_s` ends the run ("no_action").
//  - realtime: step every `period_s` on absolute deadlines with the latest action
//    (zero-order hold, zero force before the first), best-effort observations;
//    steps with no action fresh since the previous step are counted.
//
// Every wait is bounded: discovery (`discovery_timeout_s`, says what did not show
// up), the wait for the controller's policy (`require_policy_version`), each action.
// The run ends by itself after `episodes` episodes of `steps` steps, after
// `duration_s` (if > 0), or when stop() is requested (signal handler).
//
// Thread contract: run() on one thread; request_stop() from any thread or a signal
// handler (it only sets an atomic flag). DDS callbacks run on Fast DDS threads and
// only queue samples under a mutex.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/episodes.hpp"
#include "rt_controller/policy/histogram.hpp"
#include "hil/fault_injector.hpp"

namespace fuzzyrl::hil {

enum class Mode { kLockstep, kRealtime };
Mode parse_mode(const std::string& text);  // "lockstep" | "realtime"; throws std::invalid_argument
const char* mode_name(Mode mode);

struct PlantNodeConfig {
  PlantChoice plant;
  Mode mode = Mode::kLockstep;
  double period_s = 0.0;   // real time: the step period; 0 = the plant's control period
  std::uint64_t seed = 1;  // master seed (episode seeds derive from it)
  std::vector<std::vector<double>> start_states;  // full states, cycled per episode
  std::uint64_t steps = 100;   // steps per episode
  std::uint64_t episodes = 1;
  double duration_s = 0.0;     // > 0: stop after this much wall time
  int domain = 0;
  std::string record_path;     // empty: no recording
  FaultConfig faults;
  double discovery_timeout_s = 10.0;
  double action_timeout_s = 5.0;  // lockstep: the longest wait for one answer
  double resend_s = 0.2;          // lockstep: publish an unanswered observation again
  // > 0: before the first episode, wait until the controller's status reports this
  // active policy version (or newer), so every action of the run comes from it.
  std::uint64_t require_policy_version = 0;
  double policy_timeout_s = 10.0;
  // true: every episode starts on a PlantCommand "reset" (its state and seed) instead
  // of by itself; the node waits up to `command_timeout_s` for each ("no_command").
  // Between episodes the last observation is sent again every `resend_s`, so whoever
  // drives the episodes sees the end of one even over a best-effort reader.
  bool episodes_on_command = false;
  double command_timeout_s = 10.0;
};

struct EpisodeResult {
  std::uint64_t episode = 0;
  std::uint64_t steps = 0;
  double ret = 0.0;        // sum of rewards
  std::uint64_t penalty_steps = 0;  // steps with reward < 0
  bool success = false;    // cart-pole: the last quarter of the episode all inside the goal
};

struct PlantNodeSummary {
  // "done", "duration", "stopped", "no_controller", "no_action", "no_policy", "no_command"
  std::string stop_reason;
  std::string message;      // human detail for a failure
  std::vector<EpisodeResult> episodes;
  std::uint64_t steps = 0;
  std::uint64_t stale_steps = 0;      // real time: steps with no fresh action
  std::uint64_t deadline_misses = 0;  // real time: steps started more than one period late
  std::uint64_t resends = 0;
  std::uint64_t actions_received = 0;
  std::uint64_t actions_ignored = 0;  // lockstep: answers to an observation not awaited
  std::uint64_t hold_actions = 0;
  std::uint64_t commands = 0;
  std::uint64_t commands_repeated = 0;  // the same command_seq again: ignored
  std::uint64_t recorded_rows = 0;
  FaultCounters faults;
  // Fixed-size histograms (percentiles within ~6 %), not a sample per step: a node that
  // runs for hours stores nothing per step (a soak saw 16 bytes a step accumulate).
  policy::Histogram e2e_ns;   // observation stamp to action arrival
  policy::Histogram late_ns;  // real time: step wake-up lateness
  // CLOCK_MONOTONIC ns: node start, participant ready, controller matched, first action.
  std::int64_t start_ns = 0, participant_ns = 0, matched_ns = 0, first_action_ns = 0;
  nlohmann::json to_json() const;
};

// Runs the node until it stops by itself or request_stop(). Throws
// std::invalid_argument for a bad configuration (naming the field), std::runtime_error
// when DDS or the recording file fails.
PlantNodeSummary run_plant_node(const PlantNodeConfig& config);
// Asks a running node to finish (async-signal-safe).
void request_plant_node_stop();

std::int64_t monotonic_ns();

}  // namespace fuzzyrl::hil
