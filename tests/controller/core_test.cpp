// The controller cycle driven directly: publish rules, watchdog/HOLD, NaN handling,
// episodes, the IB history window, swaps at cycle boundaries, bumpless limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tests/controller/test_util.hpp"

namespace fuzzyrl::controller {
namespace {

using test::cartpole_obs;
using test::cartpole_options;
using test::drain;
using test::make_active;
using test::random_cartpole;

constexpr std::int64_t kPeriod = 1'000'000;


TEST(ControllerCore, StartsSilentThenOneActionPerNewObservation) {
  ControllerCore core(cartpole_options());
  const auto p = random_cartpole(1, 7);
  core.slot().offer(make_active(p));
  std::int64_t t = 0;
  EXPECT_FALSE(core.cycle(t += kPeriod));  // no observation yet: STARTING, nothing sent
  EXPECT_EQ(core.counters().state.load(), static_cast<std::uint8_t>(State::kStarting));
  core.write_observation(cartpole_obs(1));
  EXPECT_TRUE(core.cycle(t += kPeriod));
  EXPECT_FALSE(core.cycle(t += kPeriod)) << "same observation: no second answer";
  core.write_observation(cartpole_obs(2));
  EXPECT_TRUE(core.cycle(t += kPeriod));
  const auto actions = drain(core);
  ASSERT_EQ(actions.size(), 2u);
  const auto compiled = policy::CompiledPolicy::compile(p, policy::cartpole_spec());
  for (const auto& a : actions) {
    EXPECT_EQ(a.policy_version, 7u);
    EXPECT_FALSE(a.hold);
    EXPECT_EQ(a.n_values, 1u);
    const std::vector<double> expected = test::expected_cartpole_action(compiled, a.obs_seq);
    ASSERT_EQ(expected.size(), 1u);
    EXPECT_EQ(a.values[0], expected.front());
  }
  EXPECT_EQ(actions[0].obs_seq, 1u);
  EXPECT_EQ(actions[1].obs_seq, 2u);
  EXPECT_EQ(core.counters().state.load(), static_cast<std::uint8_t>(State::kRunning));
}

TEST(ControllerCore, EveryCycleModePublishesEachCycle) {
  auto o = cartpole_options();
  o.publish_every_cycle = true;
  ControllerCore core(o);
  core.slot().offer(make_active(random_cartpole(2, 1)));
  core.write_observation(cartpole_obs(1));
  std::int64_t t = 0;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(core.cycle(t += kPeriod));
  EXPECT_EQ(drain(core).size(), 4u);
}

TEST(ControllerCore, WatchdogHoldsWithSafeActionAndResumesOnFreshData) {
  auto o = cartpole_options();
  o.safe_action = {2.5};
  ControllerCore core(o);
  core.slot().offer(make_active(random_cartpole(3, 1)));
  std::int64_t t = 0;
  core.write_observation(cartpole_obs(1));
  core.cycle(t += kPeriod);
  drain(core);
  // No new data for more than watchdog_periods (5): HOLD, one safe action.
  for (int i = 0; i < 7; ++i) core.cycle(t += kPeriod);
  EXPECT_EQ(core.counters().state.load(), static_cast<std::uint8_t>(State::kHold));
  EXPECT_EQ(core.counters().hold_entries.load(), 1u);
  auto held = drain(core);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_TRUE(held[0].hold);
  EXPECT_EQ(held[0].policy_version, 0u);
  EXPECT_EQ(held[0].values[0], 2.5);
  EXPECT_GT(core.counters().stale_cycles.load(), 0u);
  // Fresh data: RUNNING again by itself.
  core.write_observation(cartpole_obs(2));
  EXPECT_TRUE(core.cycle(t += kPeriod));
  EXPECT_EQ(core.counters().state.load(), static_cast<std::uint8_t>(State::kRunning));
  auto resumed = drain(core);
  ASSERT_EQ(resumed.size(), 1u);
  EXPECT_FALSE(resumed[0].hold);
  EXPECT_EQ(resumed[0].policy_version, 1u);
}

TEST(ControllerCore, NanAndInfObservationsAreStaleAndNeverReachThePolicy) {
  ControllerCore core(cartpole_options());
  core.slot().offer(make_active(random_cartpole(4, 1)));
  std::int64_t t = 0;
  core.write_observation(cartpole_obs(1));
  core.cycle(t += kPeriod);
  drain(core);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    auto s = cartpole_obs(static_cast<std::uint64_t>(t / kPeriod) + 10);
    s.values[1] = bad;
    core.write_observation(s);
    EXPECT_FALSE(core.cycle(t += kPeriod)) << "invalid sample answered while still RUNNING on valid data";
  }
  EXPECT_EQ(core.counters().invalid_observations.load(), 3u);
  // Only NaN from now on: the watchdog trips; the safe action answers.
  for (int i = 0; i < 10; ++i) {
    auto s = cartpole_obs(100 + static_cast<std::uint64_t>(i));
    s.values[0] = std::numeric_limits<double>::quiet_NaN();
    core.write_observation(s);
    core.cycle(t += kPeriod);
  }
  EXPECT_EQ(core.counters().state.load(), static_cast<std::uint8_t>(State::kHold));
  for (const auto& a : drain(core)) {
    EXPECT_TRUE(a.hold);
    EXPECT_TRUE(std::isfinite(a.values[0]));
  }
}

TEST(ControllerCore, NoPolicyMeansHoldButEveryObservationIsAnswered) {
  ControllerCore core(cartpole_options());
  std::int64_t t = 0;
  for (std::uint64_t s = 1; s <= 3; ++s) {
    core.write_observation(cartpole_obs(s));
    EXPECT_TRUE(core.cycle(t += kPeriod));
  }
  const auto actions = drain(core);
  ASSERT_EQ(actions.size(), 3u);
  for (const auto& a : actions) {
    EXPECT_TRUE(a.hold);
    EXPECT_EQ(a.policy_version, 0u);
  }
}

TEST(ControllerCore, SwapTakesEffectAtTheNextCycleBoundary) {
  ControllerCore core(cartpole_options());
  core.slot().offer(make_active(random_cartpole(5, 1)));
  std::int64_t t = 0;
  core.write_observation(cartpole_obs(1));
  core.cycle(t += kPeriod);
  core.slot().offer(make_active(random_cartpole(6, 2)));
  core.write_observation(cartpole_obs(2));
  core.cycle(t += kPeriod);
  const auto actions = drain(core);
  ASSERT_EQ(actions.size(), 2u);
  EXPECT_EQ(actions[0].policy_version, 1u);
  EXPECT_EQ(actions[1].policy_version, 2u);
  EXPECT_EQ(core.counters().swaps.load(), 2u);
  EXPECT_EQ(core.counters().active_version.load(), 2u);
  EXPECT_EQ(core.slot().collect(), 1u) << "the replaced policy is returned for freeing off the RT thread";
}

TEST(ControllerCore, IbWindowAdvancesPerObservationNotPerCycle) {
  CoreOptions o;
  o.spec = &policy::ib_spec();
  o.observation_values = 6;
  o.period_ns = kPeriod;
  o.watchdog_periods = 100;
  ControllerCore core(o);
  // A policy reading v@0 and v@2 only, so the answer tells which steps the window holds.
  policy::RandomPolicyOptions ro;
  ro.inputs = {"v@0", "v@2"};
  ro.inputs_per_rule = 2;
  const auto p = policy::random_policy(policy::ib_spec(), 11, ro);
  core.slot().offer(make_active(p));
  const auto compiled = policy::CompiledPolicy::compile(p, policy::ib_spec());
  std::vector<double> history;  // v of each observation, newest last
  std::int64_t t = 0;
  for (std::uint64_t seq = 1; seq <= 40; ++seq) {
    ObservationSample s;
    s.seq = seq;
    s.n_values = 6;
    s.valid = true;
    const double v = 0.37 * static_cast<double>(seq) - 5.0;
    s.values = {v, 1, 2, 3, 4, 5, 0, 0};
    history.push_back(v);
    core.write_observation(s);
    // Several cycles per observation (a fast controller against a slow plant).
    for (int c = 0; c < 3; ++c) core.cycle(t += kPeriod);
    std::vector<double> inputs(180, 0.0);
    for (std::size_t k = 0; k < 30; ++k) {
      const std::size_t idx = history.size() > k ? history.size() - 1 - k : 0;
      inputs[6 * k + 0] = history[idx];
      for (std::size_t j = 1; j < 6; ++j) inputs[6 * k + j] = static_cast<double>(j);
    }
    std::vector<double> expected(3);
    compiled.evaluate(inputs, expected);
    auto actions = drain(core);
    ASSERT_EQ(actions.size(), 1u) << "seq " << seq;
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(actions[0].values[i], expected[i]) << "seq " << seq;
  }
}

TEST(ControllerCore, NewEpisodeClearsTheWindow) {
  CoreOptions o;
  o.spec = &policy::ib_spec();
  o.observation_values = 6;
  o.period_ns = kPeriod;
  ControllerCore core(o);
  policy::RandomPolicyOptions ro;
  ro.inputs = {"v@0", "v@5"};
  ro.inputs_per_rule = 2;
  const auto p = policy::random_policy(policy::ib_spec(), 12, ro);
  core.slot().offer(make_active(p));
  std::int64_t t = 0;
  auto obs = [](std::uint64_t seq, std::uint64_t episode, double v) {
    ObservationSample s;
    s.seq = seq;
    s.episode = episode;
    s.n_values = 6;
    s.valid = true;
    s.values = {v, 0, 0, 0, 0, 0, 0, 0};
    return s;
  };
  for (std::uint64_t seq = 1; seq <= 10; ++seq) {
    core.write_observation(obs(seq, 0, 9.0));
    core.cycle(t += kPeriod);
  }
  core.write_observation(obs(1, 1, 1.0));  // new episode, seq restarts
  core.cycle(t += kPeriod);
  auto actions = drain(core);
  ASSERT_EQ(actions.size(), 11u);
  std::vector<double> inputs(180, 0.0);
  for (std::size_t k = 0; k < 30; ++k) inputs[6 * k] = 1.0;  // only the new episode's step
  std::vector<double> expected(3);
  policy::CompiledPolicy::compile(p, policy::ib_spec()).evaluate(inputs, expected);
  EXPECT_EQ(actions.back().values[0], expected[0]);
}

TEST(ControllerCore, BumplessLimitAfterSwapOnlyWhenEnabled) {
  auto o = cartpole_options();
  o.bumpless_max_step = 0.5;
  o.bumpless_actions = 3;
  o.safe_action = {0.0};
  ControllerCore core(o);
  std::int64_t t = 0;
  // Before any policy: safe action 0.
  core.write_observation(cartpole_obs(1));
  core.cycle(t += kPeriod);
  // A policy that saturates at +30 N (one rule, no dims, output 1, large alpha).
  policy::Policy p;
  p.plant = "cartpole";
  p.version = 1;
  p.rule_bases = {policy::RuleBase{"force", 10.0, {policy::Rule{{}, 1.0}}}};
  core.slot().offer(make_active(p));
  for (std::uint64_t s = 2; s <= 6; ++s) {
    core.write_observation(cartpole_obs(s));
    core.cycle(t += kPeriod);
  }
  const auto a = drain(core);
  ASSERT_EQ(a.size(), 6u);
  EXPECT_DOUBLE_EQ(a[1].values[0], 0.5);
  EXPECT_DOUBLE_EQ(a[2].values[0], 1.0);
  EXPECT_DOUBLE_EQ(a[3].values[0], 1.5);
  EXPECT_NEAR(a[4].values[0], 30.0, 1e-6) << "limit ends after bumpless_actions";
}

TEST(ControllerCore, BadOptionsThrowNamingTheOption) {
  auto o = cartpole_options();
  o.safe_action = {100.0};
  EXPECT_THROW({ ControllerCore c(o); }, std::invalid_argument);
  o = cartpole_options();
  o.watchdog_periods = 0;
  EXPECT_THROW({ ControllerCore c(o); }, std::invalid_argument);
  o = cartpole_options();
  o.observation_values = 9;
  EXPECT_THROW({ ControllerCore c(o); }, std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::controller
