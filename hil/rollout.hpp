#pragma once
// The direct in-process rollout a lockstep run over DDS must reproduce bit for bit:
// the same plant library, the same episode starts (hil/episodes.hpp), the same
// policy evaluated on the same observation window the controller keeps
// (policy::ObservationWindow, reset at each episode start), one action per
// observation.
//
// Thread contract: plain functions; allocate; any thread.
#include <cstdint>
#include <string>
#include <vector>

#include "hil/episodes.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::hil {

// One plant step: the action applied and the observation and reward reached.
struct StepRecord {
  std::uint64_t episode = 0;
  std::uint64_t step = 0;  // 1-based within the episode (the recording's "step" rows)
  std::vector<double> action;
  std::vector<double> obs;
  double reward = 0.0;
};

struct RolloutSpec {
  PlantChoice plant;
  std::uint64_t seed = 1;
  std::vector<std::vector<double>> start_states;
  std::uint64_t steps = 100;
  std::uint64_t episodes = 1;
  int history = 0;  // controller window depth; 0 = the plant spec's
};

// Throws std::invalid_argument / policy::ValidationError for a bad spec or policy.
std::vector<StepRecord> reference_rollout(const RolloutSpec& spec, const policy::Policy& policy);

// The "step" rows of a recording CSV (hil/recorder.hpp), in file order. Throws
// std::runtime_error naming the file and line when a row is malformed.
std::vector<StepRecord> read_recorded_steps(const std::string& path, std::size_t n_obs, std::size_t n_action);

struct Comparison {
  std::size_t compared = 0;
  bool identical = false;       // same count and every double bit-equal
  double max_abs_diff = 0.0;
  std::string first_difference;  // "" when identical
};
Comparison compare_steps(const std::vector<StepRecord>& expected, const std::vector<StepRecord>& actual);

}  // namespace fuzzyrl::hil
