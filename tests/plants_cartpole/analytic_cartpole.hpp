#pragma once
// The textbook cart-pole with a uniform rod (issue 3), integrated with fine RK4 under
// a force held constant over each control period: the reference the Bullet plant is
// checked against. Test-only.
#include <array>
#include <cmath>

#include "plants/cartpole/cartpole_plant.hpp"

namespace fuzzyrl::plants::testing {

using State4 = std::array<double, 4>;  // theta, theta_dot, rho, rho_dot

inline State4 derivative(const CartPoleParams& p, const State4& s, double force) {
  const double total_mass = p.cart_mass + p.pole_mass;
  const double ml = p.pole_mass * p.half_length;
  const double sin_t = std::sin(s[0]);
  const double cos_t = std::cos(s[0]);
  const double theta_ddot = (total_mass * p.gravity * sin_t - cos_t * (force + ml * s[1] * s[1] * sin_t)) /
                            ((4.0 / 3.0) * total_mass * p.half_length - ml * cos_t * cos_t);
  const double rho_ddot = (force + ml * (s[1] * s[1] * sin_t - theta_ddot * cos_t)) / total_mass;
  return {s[1], theta_ddot, s[3], rho_ddot};
}

// One control period split into `substeps` classic RK4 steps.
inline State4 analytic_step(const CartPoleParams& p, State4 s, double force, int substeps) {
  const double h = p.control_period / substeps;
  for (int i = 0; i < substeps; ++i) {
    const State4 k1 = derivative(p, s, force);
    State4 tmp;
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + 0.5 * h * k1[j];
    const State4 k2 = derivative(p, tmp, force);
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + 0.5 * h * k2[j];
    const State4 k3 = derivative(p, tmp, force);
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + h * k3[j];
    const State4 k4 = derivative(p, tmp, force);
    for (int j = 0; j < 4; ++j) s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  return s;
}

// Total mechanical energy: cart and rod kinetic energy plus the rod's potential
// energy (centre of mass at height l cos(theta) above the pivot).
inline double energy(const CartPoleParams& p, const State4& s) {
  const double total_mass = p.cart_mass + p.pole_mass;
  const double ml = p.pole_mass * p.half_length;
  const double kinetic = 0.5 * total_mass * s[3] * s[3] + ml * s[3] * s[1] * std::cos(s[0]) +
                         (2.0 / 3.0) * p.pole_mass * p.half_length * p.half_length * s[1] * s[1];
  return kinetic + ml * p.gravity * std::cos(s[0]);
}

// Horizontal momentum, conserved when no force acts.
inline double momentum(const CartPoleParams& p, const State4& s) {
  return (p.cart_mass + p.pole_mass) * s[3] + p.pole_mass * p.half_length * s[1] * std::cos(s[0]);
}

}  // namespace fuzzyrl::plants::testing
