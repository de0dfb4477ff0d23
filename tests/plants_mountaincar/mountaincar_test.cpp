// The continuous mountain car (plants/mountaincar): Gym's MountainCarContinuous-v0
// update rule, written out again here from its published definition, step by step;
// the walls; the goal reward; refused input; restarts; no allocation per step.
#include "plants/mountaincar/mountaincar_plant.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "plants/registry.hpp"
#include "tests/support/alloc_guard.hpp"

namespace fuzzyrl::plants {
namespace {

struct Reference {
  double position, velocity;
  // One step of the published rule.
  double step(double force) {
    force = std::min(1.0, std::max(-1.0, force));
    velocity += force * 0.0015 - 0.0025 * std::cos(3 * position);
    velocity = std::min(0.07, std::max(-0.07, velocity));
    position += velocity;
    position = std::min(0.6, std::max(-1.2, position));
    if (position == -1.2 && velocity < 0) velocity = 0;
    return position >= 0.45 ? 0.0 : -1.0;
  }
};

TEST(PlantsMountainCar, StepsAsThePublishedRuleFromRandomStatesAndForces) {
  const auto plant = make_mountaincar_plant();
  EXPECT_EQ(plant->name(), "mountaincar");
  ASSERT_EQ(plant->observation_names(), (std::vector<std::string>{"position", "velocity"}));
  ASSERT_EQ(plant->action_names(), (std::vector<std::string>{"force"}));
  auto state = plant->make_state();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> force(-1.5, 1.5);  // beyond the range: clamped
  std::vector<double> obs(2);
  int goal_steps = 0;
  for (int episode = 0; episode < 50; ++episode) {
    plant->reset(*state, static_cast<std::uint64_t>(episode));
    plant->observe(*state, obs);
    for (int t = 0; t < 200; ++t) {
      // From the plant's own state each step: -march=native may fuse the plant's
      // multiply-adds, which changes the last bit, and an error must not accumulate.
      Reference ref{obs[0], obs[1]};
      const double f = force(rng);
      const StepResult r = plant->step(*state, std::span<const double>(&f, 1), obs);
      const double reward = ref.step(f);
      ASSERT_EQ(r.status, StepStatus::kOk);
      ASSERT_NEAR(obs[0], ref.position, 1e-15) << "episode " << episode << " step " << t;
      ASSERT_NEAR(obs[1], ref.velocity, 1e-15) << "episode " << episode << " step " << t;
      if (std::abs(ref.position - 0.45) > 1e-12) {
        ASSERT_EQ(r.reward, reward);
      }
      goal_steps += reward == 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(goal_steps, 0);  // random forces from anywhere do reach the goal sometimes
}

TEST(PlantsMountainCar, TheLeftWallStopsTheCarAndTheRightEdgeHoldsIt) {
  const auto plant = make_mountaincar_plant();
  auto state = plant->make_state();
  std::vector<double> obs(2);
  const double left[] = {-1.15, -0.07};
  plant->set_full_state(*state, left, 0);
  const double push_left = -1.0;
  plant->step(*state, std::span<const double>(&push_left, 1), obs);
  EXPECT_EQ(obs[0], -1.2);
  EXPECT_EQ(obs[1], 0.0);
  // At the right edge the slope pushes on: with no force the car stays at 0.6, in the goal.
  const double right[] = {0.6, 0.0};
  plant->set_full_state(*state, right, 0);
  const double none = 0.0;
  for (int t = 0; t < 20; ++t) {
    const StepResult r = plant->step(*state, std::span<const double>(&none, 1), obs);
    EXPECT_EQ(obs[0], 0.6);
    EXPECT_EQ(r.reward, 0.0);
  }
}

TEST(PlantsMountainCar, FullForceFromTheValleyDoesNotClimbTheHillInOneGo) {
  // The task's point: the engine is too weak to drive straight up.
  const auto plant = make_mountaincar_plant();
  auto state = plant->make_state();
  std::vector<double> obs(2);
  const double start[] = {-0.5, 0.0};
  plant->set_full_state(*state, start, 0);
  const double push = 1.0;
  double highest = -1.2;
  for (int t = 0; t < 300; ++t) {
    plant->step(*state, std::span<const double>(&push, 1), obs);
    highest = std::max(highest, obs[0]);
  }
  EXPECT_LT(highest, 0.45);
}

TEST(PlantsMountainCar, RefusesBadActionsAndStates) {
  const auto plant = make_mountaincar_plant();
  auto state = plant->make_state();
  std::vector<double> obs(2), before(2);
  plant->reset(*state, 3);
  plant->observe(*state, before);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(plant->step(*state, std::span<const double>(&nan, 1), obs).status, StepStatus::kInvalidAction);
  plant->observe(*state, obs);
  EXPECT_EQ(obs, before);
  const std::vector<double> two = {1.0, 2.0};
  EXPECT_EQ(plant->step(*state, two, obs).status, StepStatus::kInvalidAction);
  EXPECT_THROW(plant->set_full_state(*state, std::vector<double>{0.0}, 0), std::invalid_argument);
  EXPECT_THROW(plant->set_full_state(*state, std::vector<double>{0.0, nan}, 0), std::invalid_argument);
  EXPECT_THROW(plant->set_full_state(*state, std::vector<double>{0.9, 0.0}, 0), std::invalid_argument);
  EXPECT_THROW(plant->set_full_state(*state, std::vector<double>{0.0, 0.5}, 0), std::invalid_argument);
  MountainCarParams bad;
  bad.goal_position = 0.7;
  EXPECT_THROW((void)make_mountaincar_plant(bad), std::invalid_argument);
}

TEST(PlantsMountainCar, ResetsCoverTheStateBoxAndRepeatPerSeed) {
  const auto plant = make_mountaincar_plant();
  auto a = plant->make_state(), b = plant->make_state();
  std::vector<double> oa(2), ob(2);
  double lo = 1, hi = -1;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    plant->reset(*a, seed);
    plant->reset(*b, seed);
    plant->observe(*a, oa);
    plant->observe(*b, ob);
    EXPECT_EQ(oa, ob);
    ASSERT_GE(oa[0], -1.2);
    ASSERT_LE(oa[0], 0.6);
    ASSERT_LE(std::abs(oa[1]), 0.07);
    lo = std::min(lo, oa[0]);
    hi = std::max(hi, oa[0]);
  }
  EXPECT_LT(lo, -1.1);
  EXPECT_GT(hi, 0.5);
  // The registry's evaluation starts are Gym's: in the valley, at rest.
  const PlantInfo& info = plant_info("mountaincar");
  EXPECT_TRUE(info.has_goal);
  EXPECT_EQ(info.horizon, 200);
  std::mt19937_64 rng(1);
  const std::function<double()> unit = [&rng] { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); };
  std::vector<double> s(2, 0.0);
  for (int i = 0; i < 100; ++i) {
    info.draw_evaluation_start(unit, s);
    EXPECT_GE(s[0], -0.6);
    EXPECT_LE(s[0], -0.4);
    EXPECT_EQ(s[1], 0.0);
    EXPECT_FALSE(info.in_goal(s));
  }
}

TEST(PlantsMountainCar, StepsWithoutAllocating) {
  const auto plant = make_mountaincar_plant();
  auto state = plant->make_state();
  std::vector<double> obs(2);
  plant->reset(*state, 1);
  const test_support::AllocationGuard guard(test_support::AllocationScope::kThisThread);
  for (int i = 0; i < 5000; ++i) {
    const double force = (i % 7 - 3) * 0.4;
    plant->step(*state, std::span<const double>(&force, 1), obs);
    plant->observe(*state, obs);
    plant->get_full_state(*state, obs);
  }
  EXPECT_EQ(guard.allocations(), 0);
  const test_support::AllocationGuard making(test_support::AllocationScope::kThisThread);
  auto another = plant->make_state();
  EXPECT_GT(making.allocations(), 0);  // the counter counts
}

}  // namespace
}  // namespace fuzzyrl::plants
