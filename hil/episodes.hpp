#pragma once
// How a harness run starts its episodes, shared by the plant node and the in-process
// reference rollout so that both start every episode identically (the lockstep
// guarantee is bit-for-bit equality between the two).
//
// Episode e (0-based) of a run with master seed S uses seed episode_seed(S, e). It
// starts from start_states[e % n] when start states are given (full plant states,
// Plant::set_full_state with that seed), else from Plant::reset(state, seed).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plants/plant.hpp"

namespace fuzzyrl::hil {

// SplitMix64 of (seed, episode): independent seeds per episode from one master seed.
std::uint64_t episode_seed(std::uint64_t master_seed, std::uint64_t episode);

// Which plant and its options.
struct PlantChoice {
  std::string name = "cartpole";  // a plant of the registry (plants/registry.hpp)
  double ib_setpoint = 50.0;
  bool ib_stationary = true;
};
// Throws std::invalid_argument naming the plant or option.
std::unique_ptr<plants::Plant> make_hil_plant(const PlantChoice& choice);

// Starts episode `episode` in `state` (see above). Throws std::invalid_argument when
// a start state has the wrong size or a non-finite entry.
void start_episode(const plants::Plant& plant, plants::PlantState& state,
                   const std::vector<std::vector<double>>& start_states, std::uint64_t master_seed,
                   std::uint64_t episode);

// "a,b,c" -> {a, b, c}; throws std::invalid_argument naming the bad entry.
std::vector<double> parse_state(const std::string& text);

// Row `row` (0-based, data rows) of a data set CSV: the full plant state of that row,
// read from the columns the plant's full_state_names() name (data set columns are
// prefixed "s_" or used as they are). Throws std::invalid_argument naming the file,
// line and column when the row or a column is missing or malformed.
std::vector<double> state_from_dataset(const plants::Plant& plant, const std::string& path, std::size_t row);

}  // namespace fuzzyrl::hil
