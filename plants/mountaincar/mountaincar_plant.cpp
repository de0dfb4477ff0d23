// The continuous mountain car (mountaincar_plant.hpp): two doubles of state, Gym's
// update rule, the goal-and-penalty reward.
#include "plants/mountaincar/mountaincar_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "plants/random.hpp"

namespace fuzzyrl::plants {
namespace {

class MountainCarState final : public PlantState {
 public:
  double position = -0.5;
  double velocity = 0.0;
};

MountainCarState& own(PlantState& state) {
  auto* s = dynamic_cast<MountainCarState*>(&state);
  if (s == nullptr) throw std::invalid_argument("mountaincar: the state belongs to another plant");
  return *s;
}
const MountainCarState& own(const PlantState& state) {
  const auto* s = dynamic_cast<const MountainCarState*>(&state);
  if (s == nullptr) throw std::invalid_argument("mountaincar: the state belongs to another plant");
  return *s;
}

class MountainCarPlant final : public Plant {
 public:
  explicit MountainCarPlant(const MountainCarParams& p) : p_(p) {
    for (double v : {p.power, p.gravity, p.max_speed, p.max_force, p.control_period}) {
      if (!std::isfinite(v) || v <= 0) throw std::invalid_argument("mountaincar: power, gravity, max_speed, max_force and control_period must be finite and > 0");
    }
    if (!(p.min_position < p.goal_position && p.goal_position <= p.max_position)) {
      throw std::invalid_argument("mountaincar: need min_position < goal_position <= max_position");
    }
    observation_ranges_ = {{p.min_position, p.max_position}, {-p.max_speed, p.max_speed}};
    action_ranges_ = {{-p.max_force, p.max_force}};
  }

  const std::string& name() const override { return name_; }
  const std::vector<std::string>& observation_names() const override { return observation_names_; }
  const std::vector<Range>& observation_ranges() const override { return observation_ranges_; }
  const std::vector<std::string>& action_names() const override { return action_names_; }
  const std::vector<Range>& action_ranges() const override { return action_ranges_; }
  double control_period() const override { return p_.control_period; }

  std::unique_ptr<PlantState> make_state() const override { return std::make_unique<MountainCarState>(); }

  void reset(PlantState& state, std::uint64_t seed) const override {
    MountainCarState& s = own(state);
    // Our own mixer, so a seed gives the same start on every platform and library.
    const std::uint64_t a = splitmix64(seed);
    const std::uint64_t b = splitmix64(a);
    s.position = p_.min_position + (p_.max_position - p_.min_position) * unit_from_bits(a);
    s.velocity = -p_.max_speed + 2.0 * p_.max_speed * unit_from_bits(b);
  }

  std::size_t full_state_size() const override { return 2; }
  std::vector<std::string> full_state_names() const override { return observation_names_; }
  void get_full_state(const PlantState& state, std::span<double> out) const override { observe(state, out); }

  void set_full_state(PlantState& state, std::span<const double> in, std::uint64_t /*seed*/) const override {
    if (in.size() != 2) {
      throw std::invalid_argument("mountaincar: a state has 2 values (position, velocity), got " + std::to_string(in.size()));
    }
    for (std::size_t k = 0; k < 2; ++k) {
      if (!std::isfinite(in[k])) throw std::invalid_argument("mountaincar: " + observation_names_[k] + " is not finite");
      if (in[k] < observation_ranges_[k].low || in[k] > observation_ranges_[k].high) {
        throw std::invalid_argument("mountaincar: " + observation_names_[k] + " " + std::to_string(in[k]) + " is outside [" +
                                    std::to_string(observation_ranges_[k].low) + ", " +
                                    std::to_string(observation_ranges_[k].high) + "]");
      }
    }
    MountainCarState& s = own(state);
    s.position = in[0];
    s.velocity = in[1];
  }

  void observe(const PlantState& state, std::span<double> observation) const override {
    if (observation.size() < 2) throw std::invalid_argument("mountaincar: the observation buffer needs 2 values");
    const MountainCarState& s = own(state);
    observation[kPosition] = s.position;
    observation[kVelocity] = s.velocity;
  }

  StepResult step(PlantState& state, std::span<const double> action, std::span<double> observation) const override {
    if (observation.size() < 2) throw std::invalid_argument("mountaincar: the observation buffer needs 2 values");
    MountainCarState& s = own(state);
    if (action.size() != 1 || !std::isfinite(action[0])) return {StepStatus::kInvalidAction, 0.0};
    const double force = std::clamp(action[0], -p_.max_force, p_.max_force);
    double velocity = s.velocity + p_.power * force - p_.gravity * std::cos(3.0 * s.position);
    velocity = std::clamp(velocity, -p_.max_speed, p_.max_speed);
    double position = std::clamp(s.position + velocity, p_.min_position, p_.max_position);
    if (position == p_.min_position && velocity < 0) velocity = 0.0;
    s.position = position;
    s.velocity = velocity;
    observe(state, observation);
    return {StepStatus::kOk, mountaincar_in_goal(position, p_) ? 0.0 : -1.0};
  }

 private:
  MountainCarParams p_;
  std::string name_ = "mountaincar";
  std::vector<std::string> observation_names_{"position", "velocity"};
  std::vector<Range> observation_ranges_;
  std::vector<std::string> action_names_{"force"};
  std::vector<Range> action_ranges_;
};

}  // namespace

bool mountaincar_in_goal(double position, const MountainCarParams& params) { return position >= params.goal_position; }

std::unique_ptr<Plant> make_mountaincar_plant(const MountainCarParams& params) {
  return std::make_unique<MountainCarPlant>(params);
}

}  // namespace fuzzyrl::plants
