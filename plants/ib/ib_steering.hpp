#pragma once
// The deterministic part of the Industrial Benchmark: how an action moves the
// steerings v, g, h (IB_SPEC.md §6.2), and the setpoint in stationary mode (it does
// not move). A world model of the IB learns only c and f and applies these rules
// exactly; IbModel::step() calls the same functions, so both stay identical.
//
// All functions are pure, inline, real-time safe and callable from any thread.
// Evaluate them with -ffp-contract=off if bit-exactness with the reference matters.
#include <algorithm>

namespace fuzzyrl::plants {

// Step sizes per unit action: dv = 1, dg = 10, dh = ((sin(15/180*pi) / 0.9) * 100) / 5
// (glibc's sin; checked against the formula in the tests).
inline constexpr double kIbVelocityStep = 1.0;
inline constexpr double kIbGainStep = 10.0;
inline constexpr double kIbShiftStep = 5.751534335611572;
inline constexpr double kIbSteeringMin = 0.0;
inline constexpr double kIbSteeringMax = 100.0;

// clip(x, lo, hi) = min(max(x, lo), hi), as numpy.clip.
inline double ib_clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

// One steering update: the action is clipped to [-1, 1] before scaling, the result
// to [0, 100] after (IB_SPEC.md §10 item 9).
inline double ib_next_velocity(double v, double delta_v) {
  return ib_clip(v + ib_clip(delta_v, -1.0, 1.0), kIbSteeringMin, kIbSteeringMax);
}
inline double ib_next_gain(double g, double delta_g) {
  return ib_clip(g + 10.0 * ib_clip(delta_g, -1.0, 1.0), kIbSteeringMin, kIbSteeringMax);
}
inline double ib_next_shift(double h, double delta_h) {
  return ib_clip(h + kIbShiftStep * ib_clip(delta_h, -1.0, 1.0), kIbSteeringMin, kIbSteeringMax);
}

// Effective shift he in [-1.5, 1.5] from the new h and the current setpoint p.
inline double ib_effective_shift(double h, double p) {
  return ib_clip(((5.0 * h) / 100) - (0.02 * p) - 1.5, -1.5, 1.5);
}

}  // namespace fuzzyrl::plants
