#pragma once
// The exploration policy the trainer publishes first, so that the controller (which
// only runs fuzzy policies) drives the plant with random-looking actions while the
// trainer records data from the observation and action topics.
//
// A fuzzy policy is a deterministic function of the observation, so it cannot draw
// fresh random numbers. What it can do is map a fast-changing input onto a fine
// lattice of narrow rules with random outputs, so that the action jumps to a new,
// independent level whenever the state crosses a lattice cell (every step or two):
//
//   cart-pole: 62 one-dimensional rules on theta_dot, centres every 0.2 rad/s over
//   [-6.1, 6.1], sigma = spacing / 6 (the nearest rule dominates), outputs
//   o_i = atanh(u_i) / alpha with u_i the 62 stratified levels -1 + (2i + 1) / 62 in a
//   seeded random order, alpha = 3, so the action's marginal over the cells is
//   uniform in [-30, 30] N; plus two rules on rho_dot at +-2.5 m/s (sigma 0.3) that
//   push the cart back (u = -+0.8), so the cart velocity stays in the range a
//   swing-up uses instead of drifting away.
//
// Measured in closed loop on the plant library (tests/integration_demo): the action
// histogram over 10 bins of [-30, 30] is near flat and the lag-1 autocorrelation of
// the actions is near 0, i.e. close to the paper's uniformly random actions. It is
// not i.i.d. noise: the same state gives the same action. See docs/notes/node.md.
//
// Thread contract: pure function, any thread; allocates.
#include <cstdint>
#include <string>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::trainer {

// Throws std::invalid_argument for a plant other than "cartpole" (the IB is trained
// from data files: its data need the full latent state, which no topic carries).
policy::Policy exploration_policy(const std::string& plant, std::uint64_t seed, std::uint64_t version);

}  // namespace fuzzyrl::trainer
