#pragma once
// The figures of one episode, accumulated from its step rewards, and the swing-up
// success rule. Every place that scores an episode live uses these, so that they all
// agree on what a penalty and a success are: the plant node (hil/plant_node.cpp), the
// harness' lockstep comparison (hil/runner.cpp), the recording follower behind the
// demo's report (hil/recording_follower.hpp) and the trainer node's live tracker.
//
// A step "is in the goal" when its reward is not negative (cart-pole: reward 0 inside
// the goal, -1 outside; the IB's rewards, minus its cost, are never 0 in practice).
// An episode "held the goal at the end" when its trailing run of such steps covers at
// least a quarter of it: the pole swung up and stayed up.
//
// Header-only, plain values; any thread; no allocation.
#include <cstdint>

namespace fuzzyrl::plants {

// The swing-up success rule: the last quarter of the episode or more in the goal.
inline bool held_goal_at_end(std::uint64_t trailing_goal_steps, std::uint64_t episode_steps) {
  return episode_steps > 0 && trailing_goal_steps * 4 >= episode_steps;
}

struct EpisodeFigures {
  std::uint64_t steps = 0;
  double ret = 0.0;                 // sum of the rewards
  std::uint64_t penalty_steps = 0;  // steps with a negative reward
  std::uint64_t trailing_goal = 0;  // steps in the goal since the last one outside

  void add(double reward) {
    ++steps;
    ret += reward;
    if (reward < 0) {
      ++penalty_steps;
      trailing_goal = 0;
    } else {
      ++trailing_goal;
    }
  }
  // Minus the return: cart-pole the steps outside the goal, IB the cost.
  double penalty() const { return -ret; }
  // Success over an episode of `episode_steps` steps (its planned length).
  bool held_goal(std::uint64_t episode_steps) const { return held_goal_at_end(trailing_goal, episode_steps); }
};

}  // namespace fuzzyrl::plants
