#pragma once
// One plant interface (DESIGN.md "plants/"): an immutable plant description plus a
// separate mutable state. Thousands of states may share one plant; states step
// independently on any threads.
//
// Thread contract: Plant methods are const and thread-safe. A PlantState belongs to
// one thread at a time. step() never allocates.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace fuzzyrl::plants {

struct Range {
  double low;
  double high;
};

enum class StepStatus {
  kOk,
  kInvalidAction,  // NaN or inf in the action: refused, state unchanged
};

struct StepResult {
  StepStatus status = StepStatus::kOk;
  double reward = 0.0;
};

// Everything that changes while a plant runs. Each plant defines its own.
class PlantState {
 public:
  virtual ~PlantState() = default;
};

class Plant {
 public:
  virtual ~Plant() = default;

  virtual const std::string& name() const = 0;
  virtual const std::vector<std::string>& observation_names() const = 0;
  virtual const std::vector<Range>& observation_ranges() const = 0;
  virtual const std::vector<std::string>& action_names() const = 0;
  virtual const std::vector<Range>& action_ranges() const = 0;
  // Control period in seconds (cart-pole 0.02).
  virtual double control_period() const = 0;

  // Allocates a state (not a hot path).
  virtual std::unique_ptr<PlantState> make_state() const = 0;
  // Resets from a seed: the plant's own initial distribution.
  virtual void reset(PlantState& state, std::uint64_t seed) const = 0;
  // Full internal state, enough to restart the plant exactly (cart-pole: the
  // observation; IB: every latent variable). Size is full_state_size().
  virtual std::size_t full_state_size() const = 0;
  virtual std::vector<std::string> full_state_names() const = 0;
  virtual void get_full_state(const PlantState& state, std::span<double> out) const = 0;
  // Throws std::invalid_argument naming the bad entry.
  virtual void set_full_state(PlantState& state, std::span<const double> in, std::uint64_t seed) const = 0;

  // Writes the current observation (observation_names().size() values).
  virtual void observe(const PlantState& state, std::span<double> observation) const = 0;
  // Applies `action` (clipped to action_ranges()) for one control period, writes the
  // observation reached. A NaN/inf action returns kInvalidAction and changes nothing.
  virtual StepResult step(PlantState& state, std::span<const double> action,
                          std::span<double> observation) const = 0;
};

// A plant of the registry (plants/registry.hpp) by name, in its default
// configuration; throws std::invalid_argument for an unknown name.
std::unique_ptr<Plant> make_plant(const std::string& name);

}  // namespace fuzzyrl::plants
