#pragma once
// The exploration policies the trainer publishes first, so that the controller drives
// the plant with random actions while the trainer records data from the observation
// and action topics.
//
// "uniform" (the default, the paper's data sets: uniformly random actions): a
// policy::PolicyKind::kUniformRandom policy. The controller draws every action
// uniformly in the action range from a hash of the seed and the observation (no rules;
// see policy.hpp), so along a trajectory the actions are independent uniform draws.
//
// "lattice" (kept for comparison; before the uniform kind existed): a fuzzy policy that
// maps a fast-changing input onto a fine lattice of narrow rules with random outputs,
// so that the action jumps to a new level whenever the state crosses a lattice cell:
//
//   cart-pole: 62 one-dimensional rules on theta_dot, centres every 0.2 rad/s over
//   [-6.1, 6.1], sigma = spacing / 6 (the nearest rule dominates), outputs
//   o_i = atanh(u_i) / alpha with u_i the 62 stratified levels -1 + (2i + 1) / 62 in a
//   seeded random order, alpha = 3, so the action's marginal over the cells is
//   uniform in [-30, 30] N; plus two rules on rho_dot at +-2.5 m/s (sigma 0.3) that
//   push the cart back (u = -+0.8), so the cart velocity stays in the range a
//   swing-up uses instead of drifting away.
//
// Offline, a data set of i.i.d. uniform actions gave better policies than the lattice's
// (docs/notes/node.md), which is why "uniform" is the default.
//
// Thread contract: pure function, any thread; allocates.
#include <cstdint>
#include <string>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::trainer {

enum class ExplorationKind { kUniform, kLattice };
// "uniform" / "lattice"; throws std::invalid_argument naming anything else.
ExplorationKind parse_exploration(const std::string& name);
const char* exploration_name(ExplorationKind kind);

// Throws std::invalid_argument for a plant whose observation is not its whole state
// (the IB is trained from data files: its data need the full latent state, which no
// topic carries), and for the lattice on a plant without theta_dot and rho_dot.
policy::Policy exploration_policy(const std::string& plant, ExplorationKind kind, std::uint64_t seed,
                                  std::uint64_t version);

// One line for logs and provenance: what the exploration of `kind` does.
std::string exploration_note(ExplorationKind kind);

}  // namespace fuzzyrl::trainer
