#pragma once
// The Industrial Benchmark behind the common Plant interface (plants/plant.hpp).
//
// Observation (v, g, h, p, c, f) in that order; actions (delta_v, delta_g,
// delta_h), each clipped to [-1, 1]; reward -c - 3f; control_period() = 1.0 (the
// IB step is dimensionless). The setpoint p is fixed per episode (IbConfig) unless
// `stationary` is false, in which case it drifts as in the reference's
// non-stationary mode.
//
// reset(state, seed) seeds the plant's own generator (IbFastRandom, plants/ib/ib.hpp)
// and runs the reference constructor (three setpoint draws plus one zero-action
// step). full_state_names() lists every variable of the IB state (IB_SPEC.md §3, the
// golden-file column names); set_full_state() restarts the benchmark exactly from
// such a row with a freshly seeded generator.
//
// Thread contract: the plant is immutable and thread-safe; a state belongs to one
// thread at a time. step()/observe() are real-time safe (no allocation, no locks).
#include <memory>

#include "plants/plant.hpp"

namespace fuzzyrl::plants {

struct IbConfig {
  double setpoint = 50;    // initial setpoint p0 in [0, 100]
  bool stationary = true;  // false: the reference's drifting-setpoint mode
};

// Throws std::invalid_argument if config.setpoint is not in [0, 100].
std::unique_ptr<Plant> make_ib_plant(const IbConfig& config = {});

}  // namespace fuzzyrl::plants
