// The IB behind plants/plant.hpp: IbModel + IbState + the port's own generator.
#include "plants/ib/ib_plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "plants/ib/ib.hpp"

namespace fuzzyrl::plants {
namespace {

// The state of one IB episode: the benchmark's variables and its own random stream.
class IbPlantState final : public PlantState {
 public:
  IbState ib;
  IbFastRandom rng;
};

IbPlantState& cast(PlantState& state) {
  auto* s = dynamic_cast<IbPlantState*>(&state);
  if (!s) throw std::invalid_argument("ib plant: the state was not made by this plant's make_state()");
  return *s;
}

const IbPlantState& cast(const PlantState& state) {
  const auto* s = dynamic_cast<const IbPlantState*>(&state);
  if (!s) throw std::invalid_argument("ib plant: the state was not made by this plant's make_state()");
  return *s;
}

class IbPlant final : public Plant {
 public:
  explicit IbPlant(const IbConfig& config) : config_(config), model_(config.stationary) {
    if (!(config.setpoint >= 0.0 && config.setpoint <= 100.0)) {
      throw std::invalid_argument("ib plant: setpoint " + std::to_string(config.setpoint) + " is not in [0, 100]");
    }
  }

  const std::string& name() const override { return name_; }
  const std::vector<std::string>& observation_names() const override { return observation_names_; }
  const std::vector<Range>& observation_ranges() const override { return observation_ranges_; }
  const std::vector<std::string>& action_names() const override { return action_names_; }
  const std::vector<Range>& action_ranges() const override { return action_ranges_; }
  double control_period() const override { return 1.0; }

  std::unique_ptr<PlantState> make_state() const override {
    auto state = std::make_unique<IbPlantState>();
    reset(*state, 0);
    return state;
  }

  void reset(PlantState& state, std::uint64_t seed) const override {
    auto& s = cast(state);
    s.rng.seed_with(seed);
    model_.reset(s.ib, config_.setpoint, s.rng);
  }

  std::size_t full_state_size() const override { return kIbStateSize; }
  std::vector<std::string> full_state_names() const override {
    return {ib_state_names().begin(), ib_state_names().end()};
  }
  void get_full_state(const PlantState& state, std::span<double> out) const override {
    ib_state_to_vector(cast(state).ib, out);
  }
  void set_full_state(PlantState& state, std::span<const double> in, std::uint64_t seed) const override {
    auto& s = cast(state);
    IbState restored = ib_state_from_vector(in);  // validates before anything changes
    s.ib = restored;
    s.rng.seed_with(seed);
  }

  // Real-time safe: no allocation (the casts are static after the first check).
  void observe(const PlantState& state, std::span<double> observation) const override {
    write_observation(static_cast<const IbPlantState&>(state).ib, observation);
  }

  StepResult step(PlantState& state, std::span<const double> action, std::span<double> observation) const override {
    auto& s = static_cast<IbPlantState&>(state);
    if (action.size() < 3 || !std::isfinite(action[0]) || !std::isfinite(action[1]) || !std::isfinite(action[2])) {
      return {StepStatus::kInvalidAction, 0.0};
    }
    model_.step(s.ib, action[0], action[1], action[2], s.rng);
    write_observation(s.ib, observation);
    return {StepStatus::kOk, s.ib.reward};
  }

 private:
  static void write_observation(const IbState& ib, std::span<double> out) {
    out[0] = ib.v;
    out[1] = ib.g;
    out[2] = ib.h;
    out[3] = ib.p;
    out[4] = ib.c;
    out[5] = ib.f;
  }

  IbConfig config_;
  IbModel model_;
  std::string name_ = "ib";
  std::vector<std::string> observation_names_ = {"v", "g", "h", "p", "c", "f"};
  // v, g, h, p are clipped to [0, 100]. f <= basic fatigue <= 30000/100 = 300.
  // The noise-free consumption stays below exp(8.5) + 25 * 2.23 ~ 4970; its
  // Gaussian noise (sd up to ~26) can step a little outside [0, 5000].
  std::vector<Range> observation_ranges_ = {{0, 100}, {0, 100}, {0, 100}, {0, 100}, {0, 5000}, {0, 300}};
  std::vector<std::string> action_names_ = {"delta_v", "delta_g", "delta_h"};
  std::vector<Range> action_ranges_ = {{-1, 1}, {-1, 1}, {-1, 1}};
};

}  // namespace

std::unique_ptr<Plant> make_ib_plant(const IbConfig& config) { return std::make_unique<IbPlant>(config); }

}  // namespace fuzzyrl::plants
