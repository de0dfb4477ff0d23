// The IB behind the Plant interface: names and order, clipping, refused actions,
// reward, full-state restart, no allocation per step.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "plants/ib/ib_plant.hpp"
#include "tests/support/alloc_guard.hpp"

namespace fuzzyrl::plants {
namespace {

using Obs = std::array<double, 6>;

TEST(PlantsIbPlant, DescribesItself) {
  const auto plant = make_ib_plant();
  EXPECT_EQ(plant->name(), "ib");
  EXPECT_EQ(plant->observation_names(), (std::vector<std::string>{"v", "g", "h", "p", "c", "f"}));
  EXPECT_EQ(plant->action_names(), (std::vector<std::string>{"delta_v", "delta_g", "delta_h"}));
  ASSERT_EQ(plant->observation_ranges().size(), 6u);
  ASSERT_EQ(plant->action_ranges().size(), 3u);
  for (const auto& r : plant->action_ranges()) {
    EXPECT_EQ(r.low, -1.0);
    EXPECT_EQ(r.high, 1.0);
  }
  EXPECT_EQ(plant->control_period(), 1.0);
  EXPECT_EQ(plant->full_state_size(), plant->full_state_names().size());
  EXPECT_EQ(plant->full_state_names().front(), "p");
}

TEST(PlantsIbPlant, RejectsSetpointOutsideRange) {
  EXPECT_THROW(make_ib_plant({.setpoint = -1, .stationary = true}), std::invalid_argument);
  EXPECT_THROW(make_ib_plant({.setpoint = 101, .stationary = true}), std::invalid_argument);
}

TEST(PlantsIbPlant, ObservationOrderRewardAndFixedSetpoint) {
  const auto plant = make_ib_plant({.setpoint = 70, .stationary = true});
  auto state = plant->make_state();
  plant->reset(*state, 11);
  Obs obs{};
  plant->observe(*state, obs);
  EXPECT_EQ(obs[0], 50.0);  // v, g, h start at 50
  EXPECT_EQ(obs[1], 50.0);
  EXPECT_EQ(obs[2], 50.0);
  EXPECT_EQ(obs[3], 70.0);
  const double a[3] = {1.0, -1.0, 0.5};
  for (int t = 0; t < 200; ++t) {
    const auto r = plant->step(*state, a, obs);
    ASSERT_EQ(r.status, StepStatus::kOk);
    EXPECT_EQ(r.reward, -((3.0 * obs[5]) + obs[4]));  // -c - 3f
    EXPECT_EQ(obs[3], 70.0);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_GE(obs[k], plant->observation_ranges()[k].low);
      EXPECT_LE(obs[k], plant->observation_ranges()[k].high);
    }
    EXPECT_GE(obs[5], 0.0);
    EXPECT_LE(obs[5], plant->observation_ranges()[5].high);
  }
  EXPECT_EQ(obs[0], 100.0);  // v driven to its bound
  EXPECT_EQ(obs[1], 0.0);    // g driven to its bound
}

TEST(PlantsIbPlant, ActionsOutsideRangeAreClipped) {
  const auto plant = make_ib_plant();
  auto a = plant->make_state();
  auto b = plant->make_state();
  plant->reset(*a, 3);
  plant->reset(*b, 3);
  Obs oa{}, ob{};
  const double big[3] = {7.5, -1e9, 3.0};
  const double unit[3] = {1.0, -1.0, 1.0};
  for (int t = 0; t < 20; ++t) {
    const auto ra = plant->step(*a, big, oa);
    const auto rb = plant->step(*b, unit, ob);
    ASSERT_EQ(ra.status, StepStatus::kOk);
    EXPECT_EQ(oa, ob);
    EXPECT_EQ(ra.reward, rb.reward);
  }
}

TEST(PlantsIbPlant, NonFiniteActionIsRefusedAndChangesNothing) {
  const auto plant = make_ib_plant();
  auto state = plant->make_state();
  auto twin = plant->make_state();
  plant->reset(*state, 5);
  plant->reset(*twin, 5);
  std::vector<double> before(plant->full_state_size());
  std::vector<double> after(plant->full_state_size());
  plant->get_full_state(*state, before);
  const double inf = std::numeric_limits<double>::infinity();
  const double bad[][3] = {{std::nan(""), 0, 0}, {0, inf, 0}, {0, 0, -inf}};
  Obs obs{};
  for (const auto& a : bad) {
    EXPECT_EQ(plant->step(*state, a, obs).status, StepStatus::kInvalidAction);
    plant->get_full_state(*state, after);
    EXPECT_EQ(before, after);
  }
  // The random stream was not touched either: the next good step equals the twin's.
  const double good[3] = {0.2, 0.1, -0.3};
  Obs twin_obs{};
  EXPECT_EQ(plant->step(*state, good, obs).reward, plant->step(*twin, good, twin_obs).reward);
  EXPECT_EQ(obs, twin_obs);
}

TEST(PlantsIbPlant, SameSeedSameTrajectoryOtherSeedOther) {
  const auto plant = make_ib_plant();
  auto a = plant->make_state();
  auto b = plant->make_state();
  auto c = plant->make_state();
  plant->reset(*a, 42);
  plant->reset(*b, 42);
  plant->reset(*c, 43);
  Obs oa{}, ob{}, oc{};
  const double act[3] = {0.1, 0.2, 0.3};
  double sum_diff = 0;
  for (int t = 0; t < 50; ++t) {
    plant->step(*a, act, oa);
    plant->step(*b, act, ob);
    plant->step(*c, act, oc);
    EXPECT_EQ(oa, ob);
    sum_diff += std::abs(oa[4] - oc[4]);
  }
  EXPECT_GT(sum_diff, 0.0);
}

// Restart from a stored full state with a given seed: the continuation equals the
// one of a state restored the same way, and the observation is restored too.
TEST(PlantsIbPlant, FullStateRestartsExactly) {
  const auto plant = make_ib_plant({.setpoint = 30, .stationary = true});
  auto run = plant->make_state();
  plant->reset(*run, 8);
  Obs obs{};
  const double act[3] = {-0.4, 0.9, 0.6};
  for (int t = 0; t < 300; ++t) plant->step(*run, act, obs);
  std::vector<double> saved(plant->full_state_size());
  plant->get_full_state(*run, saved);

  auto r1 = plant->make_state();
  auto r2 = plant->make_state();
  plant->set_full_state(*r1, saved, 77);
  plant->set_full_state(*r2, saved, 77);
  Obs o1{}, o2{};
  plant->observe(*r1, o1);
  EXPECT_EQ(o1, obs);
  std::vector<double> back(plant->full_state_size());
  plant->get_full_state(*r1, back);
  EXPECT_EQ(back, saved);
  for (int t = 0; t < 100; ++t) {
    plant->step(*r1, act, o1);
    plant->step(*r2, act, o2);
    ASSERT_EQ(o1, o2);
  }
}

TEST(PlantsIbPlant, SetFullStateRejectsBadEntriesAndKeepsState) {
  const auto plant = make_ib_plant();
  auto state = plant->make_state();
  plant->reset(*state, 1);
  std::vector<double> saved(plant->full_state_size());
  plant->get_full_state(*state, saved);
  auto bad = saved;
  bad[1] = 150;  // v
  try {
    plant->set_full_state(*state, bad, 0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'v'"), std::string::npos) << e.what();
  }
  std::vector<double> now(plant->full_state_size());
  plant->get_full_state(*state, now);
  EXPECT_EQ(now, saved);
}

TEST(PlantsIbPlant, NonStationaryModeMovesTheSetpoint) {
  const auto plant = make_ib_plant({.setpoint = 50, .stationary = false});
  auto state = plant->make_state();
  plant->reset(*state, 2);
  Obs obs{};
  const double act[3] = {0, 0, 0};
  double lo = 100, hi = 0;
  for (int t = 0; t < 500; ++t) {
    plant->step(*state, act, obs);
    lo = std::min(lo, obs[3]);
    hi = std::max(hi, obs[3]);
  }
  EXPECT_GT(hi - lo, 1.0);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 100.0);
}

TEST(PlantsIbPlant, StepDoesNotAllocate) {
  const auto plant = make_ib_plant();
  auto state = plant->make_state();
  plant->reset(*state, 9);
  Obs obs{};
  const double act[3] = {0.5, -0.5, 0.25};
  for (int t = 0; t < 10; ++t) plant->step(*state, act, obs);  // warm-up
  // Counted in every thread (STYLE.md "The proof").
  const test_support::AllocationGuard guard;
  for (int t = 0; t < 10000; ++t) {
    const double a[3] = {std::sin(t * 0.1), std::cos(t * 0.07), (t % 3) - 1.0};
    plant->step(*state, a, obs);
    plant->observe(*state, obs);
  }
  const double nan_action[3] = {std::nan(""), 0, 0};
  plant->step(*state, nan_action, obs);
  plant->reset(*state, 10);
  EXPECT_EQ(guard.allocations(), 0);
}

TEST(PlantsIbPlant, StatesStepIndependentlyOnThreads) {
  const auto plant = make_ib_plant();
  constexpr int kThreads = 2;
  std::vector<double> rewards(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      auto s = plant->make_state();
      plant->reset(*s, 1234);
      Obs o{};
      const double a[3] = {0.3, -0.2, 0.1};
      double sum = 0;
      for (int t = 0; t < 2000; ++t) sum += plant->step(*s, a, o).reward;
      rewards[static_cast<std::size_t>(i)] = sum;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(rewards[0], rewards[1]);
}

}  // namespace
}  // namespace fuzzyrl::plants
