#pragma once
// The continuous mountain car: an underpowered car in a valley between two hills,
// which must swing back and forth to reach the top of the right hill. The FPSRL paper
// of 2017 (Hein et al., "Particle swarm optimization for generating interpretable
// fuzzy reinforcement learning policies") used it beside the cart-pole.
//
// Dynamics: OpenAI Gym's MountainCarContinuous-v0, chosen because it is the one
// definition with a continuous force that is fully published and widely reproduced:
//   velocity' = clip(velocity + power * force - 0.0025 cos(3 position), -0.07, 0.07)
//   position' = clip(position + velocity', -1.2, 0.6)
//   at the left wall (position' = -1.2 while velocity' < 0) velocity' = 0
// with force clipped to [-1, 1] and power 0.0015. One step is one control period.
//
// Reward: as the 2017 paper's benchmarks and our cart-pole, a goal region and a step
// penalty: 0 when the state reached has position >= 0.45 (Gym's goal), else -1. Gym
// ends its episode at the goal; here the episode runs its full length, and a good
// policy stays up (at 0.6 the slope pushes the car against the clip). Gym's energy
// term (-0.1 force^2) and its +100 bonus are left out: the penalty form is what the
// project's goal rule, success rule and pruning share (plants/registry.hpp).
//
// State and observation: (position, velocity), the whole state (a recorded
// observation restarts the plant). reset(seed) draws the data-set protocol's start:
// position ~ U[-1.2, 0.6], velocity ~ U[-0.07, 0.07], so random-force trajectories
// cover the hills as well as the valley. The evaluation starts are Gym's, position ~
// U[-0.6, -0.4] at rest (the registry's draw).
//
// Thread contract: the plant is immutable after construction; all its methods are
// const and may be called from any thread at once. A state belongs to one thread at
// a time. step(), observe() and get_full_state() are real-time safe: no allocation,
// no locks, no exceptions for valid input.
#include <memory>

#include "plants/plant.hpp"

namespace fuzzyrl::plants {

struct MountainCarParams {
  double power = 0.0015;
  double gravity = 0.0025;  // the cos(3 position) term's factor
  double min_position = -1.2;
  double max_position = 0.6;
  double max_speed = 0.07;
  double goal_position = 0.45;
  double max_force = 1.0;
  double control_period = 0.02;  // seconds per step when run in real time
};

// Indices into the observation / full state.
enum MountainCarIndex : std::size_t { kPosition = 0, kVelocity = 1 };

// Throws std::invalid_argument naming a non-finite or inconsistent parameter.
std::unique_ptr<Plant> make_mountaincar_plant(const MountainCarParams& params = {});

// The goal rule: the position of `observation` is at or past the goal.
bool mountaincar_in_goal(double position, const MountainCarParams& params = {});

}  // namespace fuzzyrl::plants
