#pragma once
// The cart-pole's own equations of motion as a world model: a policy's fitness on the
// true dynamics at the model engine's speed, where the Bullet plant costs ~1.2 s of
// CPU per 100 x 500 evaluation (docs/notes/fpsrl.md, "The 2-rule question").
//
// The textbook cart-pole with a uniform rod and the constants of
// plants/cartpole/cartpole_plant.hpp (the paper's and CLSquare's), integrated as the
// plant integrates it: classic RK4 at `substeps` steps per control period (CLSquare:
// 10 per 0.02 s) under the force held over the period and clamped to +-30 N; theta
// wrapped into [-pi, pi] after the period; reward 0 when the reached state is in the
// goal region (|theta| < 0.5 and |rho| < 0.5), else -1. The Bullet plant follows the
// same equations to ~1e-9 rad (tests/plants_cartpole/cartpole_dynamics_test.cpp), so
// this model's F is the real plant's F up to a start state where such a difference
// flips a goal step (tests/trainer_model/cartpole_equations_test.cpp measures both).
// Lanes of eight doubles (simd.hpp) with a polynomial sin and cos (2e-16); each
// rollout's values depend on that rollout alone.
//
// Model file: {"format": "fuzzyrl.world_model", "format_version": 1, "plant":
// "cartpole", "networks": {}, "options": {"dynamics": "equations", "substeps": 10}},
// written by `fuzzyrl model equations`; every command that takes --model reads it.
//
// Thread contract: as WorldModel (immutable, shared; step() allocates nothing).
#include <memory>

#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {

// Throws std::invalid_argument unless 1 <= substeps <= 1000.
std::unique_ptr<WorldModel> make_cartpole_equations_model(int substeps = 10);

}  // namespace fuzzyrl::trainer
