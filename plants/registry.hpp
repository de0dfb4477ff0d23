#pragma once
// The plants fuzzyrl knows, one descriptor each. Every layer above asks the registry
// what a plant is like (does it have a goal? where do its evaluation rollouts start?
// how long are they?) instead of comparing its name, so a new plant is its own folder
// plus one entry in plants/registry.cpp.
//
// What lives here is what the plant layer knows. The layers above keep their own
// per-plant parts, each in one place: the policy runtime's input spec
// (rt_controller/policy/policy.cpp), the wire id (idl/plant_ids.hpp), the world model
// (trainer/model) and the demo plan (tools/cli/cmd_demo.cpp).
//
// Thread contract: the registry is built once, on first use, and immutable after; any
// thread may read it.
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plants/dataset/dataset.hpp"
#include "plants/plant.hpp"

namespace fuzzyrl::plants {

// Where the evaluation rollouts of a policy start.
enum class StartStates {
  kPlantReset,   // the plant's own reset distribution (cart-pole: theta ~ U[-pi, pi])
  kDatasetRows,  // rows of a data set, which the caller names (IB: `--data`)
};

struct PlantInfo {
  std::string name;   // the --plant value, and the plant name of policies, models and data sets
  std::string title;  // how reports name it: "cart-pole swing-up"
  std::unique_ptr<Plant> (*make)() = nullptr;  // the plant with its default configuration
  // A goal plant rewards 0 inside its goal region and -1 outside. Its penalty counts
  // the steps outside, an episode succeeds when it holds the goal at the end
  // (plants/episode_figures.hpp), and the goal-based options (failure penalty, goal
  // shaping, pruning, training until live success) apply to it alone.
  bool has_goal = false;
  // A goal plant's goal region, on an observation: step() rewards 0 exactly here.
  bool (*in_goal)(std::span<const double> observation) = nullptr;
  // The observation steps a policy's inputs span (the IB's window: 30).
  int history = 1;
  // The paper's evaluation rollouts: horizon T and discount gamma.
  int horizon = 0;
  double gamma = 0;
  StartStates evaluation_starts = StartStates::kPlantReset;
  // kPlantReset: draws one evaluation start state into `state` (full_state_size()
  // values, zero before the call) from `unit`, a stream of uniform draws in [0, 1).
  void (*draw_evaluation_start)(const std::function<double()>& unit, std::span<double> state) = nullptr;
  // The dynamics are symmetric under negating state and action, so a policy may mirror
  // half of its rules (`--mirror`).
  bool mirror_symmetric = false;
  // The observation starts with a pole angle and a cart position (theta, _, rho):
  // the shaping that measures the pole tip's way to the goal applies.
  bool pole_tip = false;
  // The paper's batch data set protocol (trajectories, steps, setpoints).
  DatasetConfig paper_dataset;
  // The observation is the whole state: a recorded observation restarts the plant,
  // so data recorded from the DDS topics is a data set (the IB hides latent state).
  bool observation_is_state = true;
};

// Every known plant, in a fixed order.
const std::vector<PlantInfo>& plant_registry();
// The plant's descriptor, or nullptr.
const PlantInfo* find_plant_info(const std::string& name);
// The plant's descriptor; throws std::invalid_argument "unknown plant 'x' (known: ...)".
const PlantInfo& plant_info(const std::string& name);
// One shared instance of the plant in its default configuration, made on first use
// (a plant is immutable and thread-safe), for reading its names and ranges in loops.
// Throws std::invalid_argument for an unknown name.
const Plant& shared_plant(const std::string& name);
// "cartpole, ib": for messages and --help.
std::string known_plant_names(const std::string& separator = ", ");
std::vector<std::string> plant_names();

}  // namespace fuzzyrl::plants
