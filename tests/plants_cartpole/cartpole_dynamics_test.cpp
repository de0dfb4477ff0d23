// The Bullet cart-pole against the analytic equations of motion, its conservation
// laws, sign conventions, reward, wrap, bad input and resets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "tests/plants_cartpole/analytic_cartpole.hpp"

namespace fuzzyrl::plants {
namespace {

using testing::State4;

// Bound on |theta_bullet - theta_analytic| over 2 s (100 control steps) with the
// default 10 RK4 substeps. Measured: 1.6e-10 .. 9.6e-10 rad in the cases below, worst
// 1.2e-8 rad over 50 random-force trajectories; the error falls 16x per halving of
// the substep (RK4 truncation), so the reference is exact enough (docs/notes/cartpole.md).
constexpr double kAngleErrorBound = 5e-8;
constexpr double kStateErrorBound = 5e-7;  // theta_dot, rho, rho_dot (m, m/s, rad/s)
constexpr int kReferenceSubsteps = 200;  // analytic RK4 at 0.1 ms: its own error is negligible

struct Comparison {
  double max_angle_error = 0;
  double max_state_error = 0;
};

double angle_difference(double a, double b) { return std::abs(wrap_angle(a - b)); }

// Runs the plant and the analytic model side by side from `init` under `forces`.
Comparison compare_with_analytic(const State4& init, const std::vector<double>& forces) {
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.set_full_state(*state, init, 0);
  State4 reference = init;
  Comparison result;
  double observation[4];
  for (double force : forces) {
    const double applied = std::clamp(force, -30.0, 30.0);
    EXPECT_EQ(plant.step(*state, std::span<const double>(&force, 1), observation).status, StepStatus::kOk);
    reference = testing::analytic_step(plant.params(), reference, applied, kReferenceSubsteps);
    result.max_angle_error = std::max(result.max_angle_error, angle_difference(observation[0], reference[0]));
    for (int j = 1; j < 4; ++j) {
      result.max_state_error = std::max(result.max_state_error, std::abs(observation[j] - reference[j]));
    }
  }
  std::printf("max angle error %.3g rad, max other-state error %.3g\n", result.max_angle_error,
              result.max_state_error);
  return result;
}

TEST(PlantsCartpoleDynamics, MatchesAnalyticFromHangingDownWithPush) {
  std::vector<double> forces(100, 0.0);
  std::fill(forces.begin(), forces.begin() + 10, 20.0);  // 0.2 s push, then free swing
  const Comparison c = compare_with_analytic({std::numbers::pi, 0, 0, 0}, forces);
  EXPECT_LT(c.max_angle_error, kAngleErrorBound);
  EXPECT_LT(c.max_state_error, kStateErrorBound);
}

TEST(PlantsCartpoleDynamics, MatchesAnalyticFromNearUpright) {
  const Comparison c = compare_with_analytic({0.01, 0, 0, 0}, std::vector<double>(100, 0.0));
  EXPECT_LT(c.max_angle_error, kAngleErrorBound);
  EXPECT_LT(c.max_state_error, kStateErrorBound);
}

TEST(PlantsCartpoleDynamics, MatchesAnalyticUnderRandomForces) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> force(-40.0, 40.0);  // some beyond the clip
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<double> forces(100);
    for (double& f : forces) f = force(rng);
    const State4 init{std::uniform_real_distribution<double>(-3.0, 3.0)(rng), 0.5, -0.2, 0.1};
    const Comparison c = compare_with_analytic(init, forces);
    EXPECT_LT(c.max_angle_error, kAngleErrorBound) << "trial " << trial;
    EXPECT_LT(c.max_state_error, kStateErrorBound) << "trial " << trial;
  }
}

TEST(PlantsCartpoleDynamics, ConservesEnergyAndMomentumWithoutForce) {
  CartPolePlant plant;
  auto state = plant.make_state();
  const State4 init{2.0, 1.5, 0.3, -0.4};
  plant.set_full_state(*state, init, 0);
  const double e0 = testing::energy(plant.params(), init);
  const double p0 = testing::momentum(plant.params(), init);
  State4 s;
  double max_energy_drift = 0, max_momentum_drift = 0;
  const double zero = 0.0;
  for (int i = 0; i < 500; ++i) {  // 10 s of free swinging, through the top
    plant.step(*state, std::span<const double>(&zero, 1), s);
    max_energy_drift = std::max(max_energy_drift, std::abs(testing::energy(plant.params(), s) - e0));
    max_momentum_drift = std::max(max_momentum_drift, std::abs(testing::momentum(plant.params(), s) - p0));
  }
  std::printf("energy %.6f J: max drift %.3g J; momentum max drift %.3g\n", e0, max_energy_drift,
              max_momentum_drift);
  EXPECT_LT(max_energy_drift, 1e-9);
  EXPECT_LT(max_momentum_drift, 1e-9);
}

TEST(PlantsCartpoleDynamics, PositiveForceAcceleratesCartTowardsPositiveRho) {
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.set_full_state(*state, State4{0, 0, 0, 0}, 0);
  const double push = 10.0;
  State4 s;
  plant.step(*state, std::span<const double>(&push, 1), s);
  EXPECT_GT(s[kRhoDot], 0.0);
  EXPECT_GT(s[kRho], 0.0);
  // The upright pole is left behind: it leans towards -rho.
  EXPECT_LT(s[kThetaDot], 0.0);
  EXPECT_LT(s[kTheta], 0.0);
}

TEST(PlantsCartpoleDynamics, PoleLeaningTowardsPositiveRhoFallsThatWay) {
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.set_full_state(*state, State4{0.1, 0, 0, 0}, 0);
  const double zero = 0.0;
  State4 s;
  for (int i = 0; i < 10; ++i) plant.step(*state, std::span<const double>(&zero, 1), s);
  EXPECT_GT(s[kTheta], 0.1);
  EXPECT_GT(s[kThetaDot], 0.0);
  // Reaction: the cart moves the other way.
  EXPECT_LT(s[kRhoDot], 0.0);
}

TEST(PlantsCartpoleDynamics, HangingPoleAtRestStaysAtRest) {
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.set_full_state(*state, State4{std::numbers::pi, 0, 0, 0}, 0);
  const double zero = 0.0;
  State4 s;
  for (int i = 0; i < 100; ++i) plant.step(*state, std::span<const double>(&zero, 1), s);
  EXPECT_NEAR(std::abs(s[kTheta]), std::numbers::pi, 1e-12);
  EXPECT_NEAR(s[kThetaDot], 0.0, 1e-12);
  EXPECT_NEAR(s[kRho], 0.0, 1e-12);
}

TEST(PlantsCartpoleDynamics, ForceIsClippedToThirtyNewtons) {
  CartPolePlant plant;
  auto a = plant.make_state();
  auto b = plant.make_state();
  plant.set_full_state(*a, State4{0.5, 0, 0, 0}, 0);
  plant.set_full_state(*b, State4{0.5, 0, 0, 0}, 0);
  State4 sa, sb;
  const double huge = 1e6, limit = 30.0;
  plant.step(*a, std::span<const double>(&huge, 1), sa);
  plant.step(*b, std::span<const double>(&limit, 1), sb);
  EXPECT_EQ(sa, sb);
  const double neg_huge = -1e6, neg_limit = -30.0;
  plant.step(*a, std::span<const double>(&neg_huge, 1), sa);
  plant.step(*b, std::span<const double>(&neg_limit, 1), sb);
  EXPECT_EQ(sa, sb);
}

TEST(PlantsCartpoleDynamics, AngleStaysWrappedWhileSpinning) {
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.set_full_state(*state, State4{0, 15.0, 0, 0}, 0);  // enough energy to spin over the top
  const double zero = 0.0;
  State4 s;
  int sign_flips = 0;
  double previous = 0;
  for (int i = 0; i < 500; ++i) {
    plant.step(*state, std::span<const double>(&zero, 1), s);
    ASSERT_GE(s[kTheta], -std::numbers::pi);
    ASSERT_LE(s[kTheta], std::numbers::pi);
    if (std::abs(s[kTheta] - previous) > std::numbers::pi) ++sign_flips;  // passed through +-pi
    previous = s[kTheta];
  }
  EXPECT_GE(sign_flips, 3);
  EXPECT_GT(s[kThetaDot], 0.0);  // never stopped
}

TEST(PlantsCartpoleReward, ZeroOnlyInsideTheGoalRegion) {
  CartPolePlant plant;
  EXPECT_EQ(plant.reward_of(State4{0.0, 5.0, 0.0, -3.0}), 0.0);
  EXPECT_EQ(plant.reward_of(State4{0.49, 0, -0.49, 0}), 0.0);
  EXPECT_EQ(plant.reward_of(State4{0.5, 0, 0, 0}), -1.0);
  EXPECT_EQ(plant.reward_of(State4{0, 0, 0.5, 0}), -1.0);
  EXPECT_EQ(plant.reward_of(State4{-0.6, 0, 0, 0}), -1.0);
  EXPECT_EQ(plant.reward_of(State4{std::numbers::pi, 0, 0, 0}), -1.0);
}

TEST(PlantsCartpoleReward, StepRewardsTheStateReached) {
  CartPolePlant plant;
  auto state = plant.make_state();
  // Starting outside (theta = 0.52), moving in fast: the reward is the new state's.
  plant.set_full_state(*state, State4{0.52, -3.0, 0, 0}, 0);
  const double zero = 0.0;
  State4 s;
  const StepResult r = plant.step(*state, std::span<const double>(&zero, 1), s);
  ASSERT_LT(std::abs(s[kTheta]), 0.5);
  EXPECT_EQ(r.reward, 0.0);
}

class PlantsCartpoleBadAction : public ::testing::TestWithParam<double> {};

TEST_P(PlantsCartpoleBadAction, IsRefusedAndChangesNothing) {
  CartPolePlant plant;
  auto state = plant.make_state();
  const State4 init{0.3, -0.2, 0.1, 0.05};
  plant.set_full_state(*state, init, 0);
  const double bad = GetParam();
  State4 obs{-7, -7, -7, -7};
  const StepResult r = plant.step(*state, std::span<const double>(&bad, 1), obs);
  EXPECT_EQ(r.status, StepStatus::kInvalidAction);
  State4 after;
  plant.get_full_state(*state, after);
  EXPECT_EQ(after, init);
}

INSTANTIATE_TEST_SUITE_P(NonFinite, PlantsCartpoleBadAction,
                         ::testing::Values(std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::infinity(),
                                           -std::numeric_limits<double>::infinity()));

TEST(PlantsCartpoleBadAction, WrongActionSizeIsRefused) {
  CartPolePlant plant;
  auto state = plant.make_state();
  State4 obs;
  EXPECT_EQ(plant.step(*state, std::span<const double>(), obs).status, StepStatus::kInvalidAction);
  const double two[2] = {1.0, 2.0};
  EXPECT_EQ(plant.step(*state, two, obs).status, StepStatus::kInvalidAction);
}

TEST(PlantsCartpoleBadAction, CallerBugsAreCaughtByAlwaysOnChecks) {
  CartPolePlant plant;
  auto state = plant.make_state();
  const double force = 1.0;
  double small[3];
  EXPECT_THROW(plant.step(*state, std::span<const double>(&force, 1), small), std::invalid_argument);
  EXPECT_THROW(plant.observe(*state, small), std::invalid_argument);
  // A state of another plant type.
  struct OtherState final : PlantState {};
  OtherState other;
  State4 obs;
  EXPECT_THROW(plant.step(other, std::span<const double>(&force, 1), obs), std::invalid_argument);
}

TEST(PlantsCartpoleState, SetFullStateRejectsNonFiniteNamingTheEntry) {
  CartPolePlant plant;
  auto state = plant.make_state();
  try {
    plant.set_full_state(*state, State4{0, 0, std::numeric_limits<double>::infinity(), 0}, 0);
    FAIL() << "accepted inf";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rho"), std::string::npos) << e.what();
  }
  const std::vector<double> three{0, 0, 0};
  EXPECT_THROW(plant.set_full_state(*state, three, 0), std::invalid_argument);
}

TEST(PlantsCartpoleState, SetFullStateIsExact) {
  CartPolePlant plant;
  auto state = plant.make_state();
  const State4 init{-2.5, 0.125, 3.75, -1e-3};
  plant.set_full_state(*state, init, 0);
  State4 full, obs;
  plant.get_full_state(*state, full);
  plant.observe(*state, obs);
  EXPECT_EQ(full, init);
  EXPECT_EQ(obs, init);
}

TEST(PlantsCartpoleState, RestartFromObservationContinuesBitForBit) {
  CartPolePlant plant;
  auto original = plant.make_state();
  plant.reset(*original, 42);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> force(-30.0, 30.0);
  std::vector<double> forces(200);
  for (double& f : forces) f = force(rng);
  State4 s;
  for (int i = 0; i < 100; ++i) plant.step(*original, std::span<const double>(&forces[i], 1), s);
  auto restarted = plant.make_state();
  plant.set_full_state(*restarted, s, 0);
  State4 a, b;
  for (int i = 100; i < 200; ++i) {
    plant.step(*original, std::span<const double>(&forces[i], 1), a);
    plant.step(*restarted, std::span<const double>(&forces[i], 1), b);
    ASSERT_EQ(a, b) << "step " << i;
  }
}

TEST(PlantsCartpoleState, ResetFollowsTheDatasetProtocol) {
  CartPolePlant plant;
  auto state = plant.make_state();
  double lowest = 10, highest = -10, sum = 0;
  const int n = 2000;
  for (int seed = 0; seed < n; ++seed) {
    plant.reset(*state, static_cast<std::uint64_t>(seed));
    State4 s;
    plant.observe(*state, s);
    ASSERT_GE(s[kTheta], -std::numbers::pi);
    ASSERT_LE(s[kTheta], std::numbers::pi);
    EXPECT_EQ(s[kThetaDot], 0.0);
    EXPECT_EQ(s[kRho], 0.0);
    EXPECT_EQ(s[kRhoDot], 0.0);
    lowest = std::min(lowest, s[kTheta]);
    highest = std::max(highest, s[kTheta]);
    sum += s[kTheta];
  }
  // U[-pi, pi]: mean 0 with standard error pi/sqrt(3 n) ~ 0.04; extremes near +-pi.
  EXPECT_NEAR(sum / n, 0.0, 0.2);
  EXPECT_LT(lowest, -3.0);
  EXPECT_GT(highest, 3.0);
}

TEST(PlantsCartpoleState, SameSeedSameStartDifferentSeedDifferentStart) {
  CartPolePlant plant;
  auto a = plant.make_state();
  auto b = plant.make_state();
  State4 sa, sb;
  plant.reset(*a, 5);
  plant.reset(*b, 5);
  plant.observe(*a, sa);
  plant.observe(*b, sb);
  EXPECT_EQ(sa, sb);
  plant.reset(*b, 6);
  plant.observe(*b, sb);
  EXPECT_NE(sa[kTheta], sb[kTheta]);
}

TEST(PlantsCartpoleState, ResetClearsAPreviousRun) {
  CartPolePlant plant;
  auto used = plant.make_state();
  auto fresh = plant.make_state();
  const double push = 25.0;
  State4 s;
  for (int i = 0; i < 50; ++i) plant.step(*used, std::span<const double>(&push, 1), s);
  plant.reset(*used, 9);
  plant.reset(*fresh, 9);
  State4 a, b;
  for (int i = 0; i < 50; ++i) {
    plant.step(*used, std::span<const double>(&push, 1), a);
    plant.step(*fresh, std::span<const double>(&push, 1), b);
  }
  EXPECT_EQ(a, b);
}

TEST(PlantsCartpoleDescription, NamesRangesAndPeriod) {
  CartPolePlant plant;
  EXPECT_EQ(plant.name(), "cartpole");
  EXPECT_EQ(plant.observation_names(), (std::vector<std::string>{"theta", "theta_dot", "rho", "rho_dot"}));
  EXPECT_EQ(plant.action_names(), (std::vector<std::string>{"force"}));
  ASSERT_EQ(plant.action_ranges().size(), 1u);
  EXPECT_EQ(plant.action_ranges()[0].low, -30.0);
  EXPECT_EQ(plant.action_ranges()[0].high, 30.0);
  EXPECT_EQ(plant.observation_ranges().size(), 4u);
  EXPECT_DOUBLE_EQ(plant.control_period(), 0.02);
  EXPECT_EQ(plant.full_state_size(), 4u);
  EXPECT_EQ(plant.full_state_names(), plant.observation_names());
}

TEST(PlantsCartpoleDescription, RejectsBadParameters) {
  CartPoleParams p;
  p.pole_mass = 0;
  EXPECT_THROW(CartPolePlant{p}, std::invalid_argument);
  p = {};
  p.substeps = 0;
  EXPECT_THROW(CartPolePlant{p}, std::invalid_argument);
  p = {};
  p.gravity = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CartPolePlant{p}, std::invalid_argument);
}

TEST(PlantsCartpoleDescription, FactoryMakesCartpoleAndRejectsUnknownNames) {
  auto plant = make_plant("cartpole");
  ASSERT_NE(plant, nullptr);
  EXPECT_EQ(plant->name(), "cartpole");
  try {
    make_plant("cartpol");
    FAIL() << "accepted a misspelt plant";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cartpol"), std::string::npos);
  }
}

}  // namespace
}  // namespace fuzzyrl::plants
