#pragma once
// The start states a model or real figure was computed on, named beside the figure in
// text and JSON, so that two scores of one policy are never read as one: the search
// scores on the training states and the real-plant check on the test states, both
// drawn from the same seed (fitness.hpp), and a figure without its set is ambiguous.
//   text: "test states (100, seed 1)"  (IB: "test states (100, seed 1, window starts)")
//   JSON: {"set": "test", "count": 100, "seed": 1}  (IB: plus "ib_starts")
//
// Thread contract: pure functions; any thread.
#include <string>

#include <nlohmann/json.hpp>

#include "plants/registry.hpp"
#include "rt_controller/policy/render.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::trainer {

inline nlohmann::json state_set_json(const FitnessSetup& setup) {
  nlohmann::json j{{"set", state_set_name(setup.states)}, {"count", setup.n_states}, {"seed", setup.seed}};
  const plants::PlantInfo* info = plants::find_plant_info(setup.plant);
  const bool from_data_rows = info != nullptr && info->evaluation_starts == plants::StartStates::kDatasetRows;
  if (from_data_rows) j["ib_starts"] = ib_starts_name(setup.ib_starts);
  if (from_data_rows && setup.ib_starts == IbStarts::kLive) j["ib_setpoint"] = setup.ib_setpoint;
  return j;
}

// The text of a state-set object (as state_set_json() makes, or read from a file).
inline std::string state_set_text(const nlohmann::json& set) {
  return policy::state_set_text(set.value("set", std::string("?")), set.value("count", 0), set.value("seed", 0ULL),
                                set.value("ib_starts", std::string()));
}

inline std::string state_set_text(const FitnessSetup& setup) { return state_set_text(state_set_json(setup)); }

}  // namespace fuzzyrl::trainer
