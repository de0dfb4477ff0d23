#pragma once
// The paper's cart-pole swing-up (section 3.1) with the constants of the CLSquare
// cart-pole it used. The dynamics are Bullet's (double precision): a btMultiBody
// with a prismatic cart joint and a revolute pole joint, whose accelerations come
// from Bullet's articulated-body algorithm, integrated with classic RK4 (the scheme
// of btMultiBody::useRK4Integration, run here without allocating) at `substeps`
// steps per control period, the force held over the period.
//
// State and observation: (theta, theta_dot, rho, rho_dot). theta = 0 is the pole
// upright, positive theta leans the pole towards +rho; theta is wrapped into
// [-pi, pi] after every step, so the observation is the whole state (restarting
// from an observation continues bit for bit). Positive force pushes the cart
// towards +rho. No limits on position or angle: the pole swings through.
//
// Thread contract: CartPolePlant is immutable after construction; all its methods
// are const and may be called from any thread at once. A state (make_state()) owns
// its own Bullet body (Bullet's dynamics write into it) and belongs to one thread
// at a time. step(), observe() and
// get_full_state() are real-time safe: no allocation, no locks, no exceptions for
// valid input (a NaN/inf action is a status, not an exception).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plants/plant.hpp"

namespace fuzzyrl::plants {

// Physical constants (SI units). Defaults are the paper's / CLSquare's.
struct CartPoleParams {
  double cart_mass = 1.0;
  double pole_mass = 0.1;
  double half_length = 0.5;  // uniform rod, pivot at one end: length 1 m
  double gravity = 9.81;
  double control_period = 0.02;
  int substeps = 10;         // Bullet RK4 steps per control step
  double max_force = 30.0;   // |force| is clipped to this
  double goal_angle = 0.5;   // reward 0 inside |theta| < goal_angle and |rho| < goal_position
  double goal_position = 0.5;
};

// Indices into the observation / full state.
enum CartPoleIndex : std::size_t { kTheta = 0, kThetaDot = 1, kRho = 2, kRhoDot = 3 };

class CartPolePlant final : public Plant {
 public:
  // Throws std::invalid_argument naming a non-positive or non-finite parameter.
  explicit CartPolePlant(const CartPoleParams& params = {});

  const CartPoleParams& params() const { return params_; }

  const std::string& name() const override { return name_; }
  const std::vector<std::string>& observation_names() const override { return observation_names_; }
  // theta is bounded by the wrap; the other ranges are nominal (never enforced):
  // they bound what the paper's random-force data set reaches, for scaling.
  const std::vector<Range>& observation_ranges() const override { return observation_ranges_; }
  const std::vector<std::string>& action_names() const override { return action_names_; }
  const std::vector<Range>& action_ranges() const override { return action_ranges_; }
  double control_period() const override { return params_.control_period; }

  // Builds the state's Bullet body (allocates; not real-time).
  std::unique_ptr<PlantState> make_state() const override;
  // The data set protocol: theta ~ U[-pi, pi] from `seed`, everything else 0.
  void reset(PlantState& state, std::uint64_t seed) const override;
  std::size_t full_state_size() const override { return 4; }
  std::vector<std::string> full_state_names() const override { return observation_names_; }
  void get_full_state(const PlantState& state, std::span<double> out) const override;
  // Sets the 4-state exactly (theta is not wrapped here; the next step wraps it).
  // Throws std::invalid_argument on a wrong size or a non-finite entry, naming it.
  // `seed` is unused: the cart-pole is deterministic.
  void set_full_state(PlantState& state, std::span<const double> in, std::uint64_t seed) const override;

  void observe(const PlantState& state, std::span<double> observation) const override;
  // One control period under the force action[0] clipped to [-max_force, max_force].
  // Reward 0 if |theta| < 0.5 and |rho| < 0.5 in the state reached, else -1.
  // An action that is not one finite number returns kInvalidAction and changes
  // nothing. Broken invariants throw std::invalid_argument (a state from another
  // plant, an observation buffer smaller than 4): caller bugs, checked always.
  StepResult step(PlantState& state, std::span<const double> action, std::span<double> observation) const override;

  // The reward of being in `observation` (the rule step() applies).
  double reward_of(std::span<const double> observation) const;

 private:
  CartPoleParams params_;
  std::string name_ = "cartpole";
  std::vector<std::string> observation_names_{"theta", "theta_dot", "rho", "rho_dot"};
  std::vector<Range> observation_ranges_;
  std::vector<std::string> action_names_{"force"};
  std::vector<Range> action_ranges_;
};

std::unique_ptr<Plant> make_cartpole_plant();
std::unique_ptr<Plant> make_cartpole_plant(const CartPoleParams& params);

// Wraps an angle into [-pi, pi].
double wrap_angle(double angle);

}  // namespace fuzzyrl::plants
