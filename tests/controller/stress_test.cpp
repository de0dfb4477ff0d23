// Threads as in the controller node, without DDS: an observation writer, the RT loop,
// a policy thread swapping a new version at every cycle, and a consumer that checks
// every action against the policy its version names. Run under the tsan preset too.
// Both loops: time-triggered (PeriodicLoop::run) and observation-triggered
// (PeriodicLoop::run_triggered, the observation thread posting a WakeSignal).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/policy/histogram.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "tests/controller/test_util.hpp"

namespace fuzzyrl::controller {
namespace {

// The policy of version v, reproducible on any thread.
policy::Policy policy_of(std::uint64_t v) { return test::random_cartpole(v % 61 + 1, v); }

struct Result {
  std::uint64_t actions = 0, mismatches = 0, version_regressions = 0, versions_seen = 0, timings = 0;
};

Result run_stress(std::chrono::milliseconds duration, std::int64_t period_ns, bool observation_trigger) {
  auto options = test::cartpole_options(period_ns);
  options.watchdog_periods = 1000;
  ControllerCore core(options);
  PeriodicLoop loop(period_ns);
  std::atomic<bool> stop{false};
  Result r;

  WakeSignal signal;
  std::thread rt([&] {
    auto cycle = [&](std::int64_t, std::int64_t wake) { core.cycle(wake); };
    if (observation_trigger) {
      loop.run_triggered(stop, signal, cycle);
    } else {
      loop.run(stop, cycle);
    }
  });

  std::thread observations([&] {
    std::uint64_t seq = 0;
    while (!stop.load()) {
      core.write_observation(test::cartpole_obs(++seq));
      if (observation_trigger) signal.post(monotonic_ns());
      std::this_thread::sleep_for(std::chrono::microseconds(150));
    }
  });

  // Offers version v + 1 as soon as v is active: one swap per cycle at most.
  std::thread swapper([&] {
    std::uint64_t v = 0;
    while (!stop.load()) {
      if (core.counters().active_version.load() == v) {
        core.slot().offer(test::make_active(policy_of(++v)));
      } else {
        std::this_thread::yield();
      }
      core.slot().collect();
    }
  });

  std::thread consumer([&] {
    std::map<std::uint64_t, policy::CompiledPolicy> compiled;
    std::uint64_t last_version = 0;
    policy::Histogram lateness;
    ActionSample a;
    CycleTiming t;
    auto drain = [&] {
      while (core.pop_action(a)) {
        ++r.actions;
        if (a.policy_version < last_version) ++r.version_regressions;
        last_version = a.policy_version;
        if (a.hold) continue;
        if (!compiled.contains(a.policy_version)) {
          compiled[a.policy_version] = policy::CompiledPolicy::compile(policy_of(a.policy_version), policy::cartpole_spec());
          ++r.versions_seen;
        }
        // (.at, not []: GCC 12 warns falsely with -Wnull-dereference on the latter)
        if (a.values[0] != test::expected_cartpole_action(compiled[a.policy_version], a.obs_seq).at(0)) ++r.mismatches;
      }
      while (loop.pop_timing(t)) {
        lateness.add(t.wake_ns - t.deadline_ns);
        ++r.timings;
      }
    };
    std::uint32_t seen = core.action_signal();
    while (!stop.load()) {
      drain();
      seen = core.wait_action(seen);
    }
    drain();
  });

  std::this_thread::sleep_for(duration);
  stop = true;
  rt.join();
  core.wake_writer();
  observations.join();
  swapper.join();
  consumer.join();
  return r;
}

void expect_clean(const Result& r) {
  std::fprintf(stderr, "actions %llu, versions %llu, timings %llu\n", static_cast<unsigned long long>(r.actions),
               static_cast<unsigned long long>(r.versions_seen), static_cast<unsigned long long>(r.timings));
  EXPECT_GT(r.actions, 1000u);
  EXPECT_GT(r.versions_seen, 500u) << "the swapper must have swapped many times";
  EXPECT_EQ(r.mismatches, 0u) << "an action differs from what its version computes";
  EXPECT_EQ(r.version_regressions, 0u);
  EXPECT_GT(r.timings, 1000u);
}

TEST(ControllerStress, ObservationTriggeredSwapEveryCycleEveryActionMatchesItsVersion) {
  expect_clean(run_stress(std::chrono::milliseconds(10000), 1'000'000, true));
}

// The observation-triggered loop still runs the watchdog when observations stop (the
// futex wait times out at least once per period): RUNNING -> HOLD with the safe
// action, and back to RUNNING when they resume. Waits are bounded; nothing is timed.
TEST(ControllerStress, ObservationTriggeredLoopHoldsWhenObservationsStop) {
  auto options = test::cartpole_options(1'000'000);
  options.watchdog_periods = 5;
  options.safe_action = {0.0};
  ControllerCore core(options);
  core.slot().offer(test::make_active(test::random_cartpole(3, 1)));
  PeriodicLoop loop(1'000'000);
  WakeSignal signal;
  std::atomic<bool> stop{false}, posting{true}, poster_stop{false};
  std::thread rt([&] { loop.run_triggered(stop, signal, [&](std::int64_t, std::int64_t wake) { core.cycle(wake); }); });
  std::thread poster([&] {
    std::uint64_t seq = 0;
    while (!poster_stop.load()) {
      if (posting.load()) {
        core.write_observation(test::cartpole_obs(++seq));
        signal.post(monotonic_ns());
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  auto state = [&] { return static_cast<State>(core.counters().state.load()); };
  auto wait_for = [&](State s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (state() != s && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return state() == s;
  };
  EXPECT_TRUE(wait_for(State::kRunning)) << "observations must start the controller";
  posting = false;
  const bool held = wait_for(State::kHold);
  const auto hold_entries = core.counters().hold_entries.load();
  const auto timeouts = loop.cycles() - loop.triggered_cycles();
  // Once in HOLD, the last action pushed is the safe one.
  ActionSample a, last;
  bool any = false;
  while (core.pop_action(a)) {
    last = a;
    any = true;
  }
  posting = true;
  const bool resumed = wait_for(State::kRunning);
  poster_stop = true;
  poster.join();
  stop = true;
  rt.join();
  EXPECT_TRUE(held) << "no observations: the watchdog must put the triggered loop in HOLD";
  EXPECT_GE(hold_entries, 1u);
  EXPECT_GT(timeouts, 0u) << "HOLD is reached by timeout cycles, not by posts";
  ASSERT_TRUE(any);
  EXPECT_TRUE(last.hold);
  EXPECT_EQ(last.policy_version, 0u);
  EXPECT_EQ(last.values[0], 0.0);
  EXPECT_TRUE(resumed) << "fresh observations must resume RUNNING";
}

TEST(ControllerStress, SwapEveryCycleEveryActionMatchesItsVersion) {
  expect_clean(run_stress(std::chrono::milliseconds(10000), 1'000'000, false));
}

}  // namespace
}  // namespace fuzzyrl::controller
