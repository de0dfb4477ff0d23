// The plant registry (registry.hpp): one entry per plant, and make_plant() by name.
#include "plants/registry.hpp"

#include <numbers>
#include <stdexcept>

#include "plants/cartpole/cartpole_plant.hpp"
#include "plants/ib/ib_plant.hpp"

namespace fuzzyrl::plants {
namespace {

// The paper's section 3.1 (after Hein et al. 2017): T = 500 steps of 0.02 s, gamma
// 0.994; data 100 trajectories of 100 random-force steps from theta ~ U[-pi, pi].
PlantInfo cartpole_info() {
  PlantInfo info;
  info.name = "cartpole";
  info.title = "cart-pole swing-up";
  info.make = [] { return make_cartpole_plant(); };
  info.has_goal = true;
  info.horizon = 500;
  info.gamma = 0.994;
  info.evaluation_starts = StartStates::kPlantReset;
  // Beyond the data set's theta ~ U[-pi, pi]: the cart starts anywhere in the goal's width.
  info.draw_evaluation_start = [](const std::function<double()>& unit, std::span<double> state) {
    state[kTheta] = -std::numbers::pi + 2.0 * std::numbers::pi * unit();
    state[kRho] = -0.5 + unit();
  };
  info.mirror_symmetric = true;
  info.pole_tip = true;
  info.paper_dataset.plant = info.name;
  info.paper_dataset.trajectories = 100;
  info.paper_dataset.steps = 100;
  return info;
}

// The paper's section 3.2: T = 100, gamma 0.97, start states from the data set; data
// 10 trajectories of 1,000 random-action steps at each setpoint 10, 20, ..., 100.
PlantInfo ib_info() {
  PlantInfo info;
  info.name = "ib";
  info.title = "Industrial Benchmark";
  info.make = [] { return make_ib_plant(); };
  info.history = 30;
  info.horizon = 100;
  info.gamma = 0.97;
  info.evaluation_starts = StartStates::kDatasetRows;
  info.paper_dataset.plant = info.name;
  info.paper_dataset.setpoints = {10, 20, 30, 40, 50, 60, 70, 80, 90, 100};
  info.paper_dataset.per_setpoint = 10;
  info.paper_dataset.trajectories = 100;
  info.paper_dataset.steps = 1000;
  info.observation_is_state = false;
  return info;
}

}  // namespace

const std::vector<PlantInfo>& plant_registry() {
  static const std::vector<PlantInfo> registry{cartpole_info(), ib_info()};
  return registry;
}

const PlantInfo* find_plant_info(const std::string& name) {
  for (const PlantInfo& info : plant_registry()) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

const PlantInfo& plant_info(const std::string& name) {
  if (const PlantInfo* info = find_plant_info(name)) return *info;
  throw std::invalid_argument("unknown plant '" + name + "' (known: " + known_plant_names() + ")");
}

std::vector<std::string> plant_names() {
  std::vector<std::string> names;
  for (const PlantInfo& info : plant_registry()) names.push_back(info.name);
  return names;
}

std::string known_plant_names(const std::string& separator) {
  std::string text;
  for (const PlantInfo& info : plant_registry()) {
    if (!text.empty()) text += separator;
    text += info.name;
  }
  return text;
}

std::unique_ptr<Plant> make_plant(const std::string& name) { return plant_info(name).make(); }

}  // namespace fuzzyrl::plants
