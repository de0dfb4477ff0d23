// The plant registry (registry.hpp): one entry per plant, and make_plant() by name.
#include "plants/registry.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "plants/cartpole/cartpole_plant.hpp"
#include "plants/ib/ib_plant.hpp"
#include "plants/mountaincar/mountaincar_plant.hpp"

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
  info.in_goal = [](std::span<const double> s) {
    const CartPoleParams p;
    return std::abs(s[kTheta]) < p.goal_angle && std::abs(s[kRho]) < p.goal_position;
  };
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

// Beyond the paper (the FPSRL paper of 2017 used it): Gym's continuous dynamics with a
// goal penalty (plants/mountaincar/mountaincar_plant.hpp). T = 200 steps, Gym's episode
// limit of the discrete task, leaves a good policy (about 100 steps up from the valley)
// the last quarter to hold the top; gamma 0.99. Data 100 trajectories of 100
// random-force steps from anywhere in the state box; evaluation from Gym's starts.
PlantInfo mountaincar_info() {
  PlantInfo info;
  info.name = "mountaincar";
  info.title = "mountain car";
  info.make = [] { return make_mountaincar_plant(); };
  info.has_goal = true;
  info.in_goal = [](std::span<const double> s) { return mountaincar_in_goal(s[kPosition]); };
  info.horizon = 200;
  info.gamma = 0.99;
  info.evaluation_starts = StartStates::kPlantReset;
  info.draw_evaluation_start = [](const std::function<double()>& unit, std::span<double> state) {
    state[kPosition] = -0.6 + 0.2 * unit();
    state[kVelocity] = 0.0;
  };
  info.paper_dataset.plant = info.name;
  info.paper_dataset.trajectories = 100;
  info.paper_dataset.steps = 100;
  return info;
}

}  // namespace

const std::vector<PlantInfo>& plant_registry() {
  static const std::vector<PlantInfo> registry{cartpole_info(), ib_info(), mountaincar_info()};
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

const Plant& shared_plant(const std::string& name) {
  static const std::vector<std::unique_ptr<Plant>> plants = [] {
    std::vector<std::unique_ptr<Plant>> all;
    for (const PlantInfo& info : plant_registry()) all.push_back(info.make());
    return all;
  }();
  const PlantInfo& info = plant_info(name);
  return *plants[static_cast<std::size_t>(&info - plant_registry().data())];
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
