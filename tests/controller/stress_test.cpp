// Threads as in the controller node, without DDS: an observation writer, the RT loop,
// a policy thread swapping a new version at every cycle, and a consumer that checks
// every action against the policy its version names. Run under the tsan preset too.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/controller/histogram.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "tests/controller/test_util.hpp"

namespace fuzzyrl::controller {
namespace {

// The policy of version v, reproducible on any thread.
policy::Policy policy_of(std::uint64_t v) { return test::random_cartpole(v % 61 + 1, v); }

struct Result {
  std::uint64_t actions = 0, mismatches = 0, version_regressions = 0, versions_seen = 0, timings = 0;
};

Result run_stress(std::chrono::milliseconds duration, std::int64_t period_ns) {
  auto options = test::cartpole_options(period_ns);
  options.watchdog_periods = 1000;
  ControllerCore core(options);
  PeriodicLoop loop(period_ns);
  std::atomic<bool> stop{false};
  Result r;

  std::thread rt([&] { loop.run(stop, [&](std::int64_t, std::int64_t wake) { core.cycle(wake); }); });

  std::thread observations([&] {
    std::uint64_t seq = 0;
    while (!stop.load()) {
      core.write_observation(test::cartpole_obs(++seq));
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
    Histogram lateness;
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
        if (a.values[0] != test::expected_cartpole_action(compiled[a.policy_version], a.obs_seq)[0]) ++r.mismatches;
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

TEST(ControllerStress, SwapEveryCycleEveryActionMatchesItsVersion) {
  const Result r = run_stress(std::chrono::milliseconds(10000), 1'000'000);
  std::fprintf(stderr, "actions %llu, versions %llu, timings %llu\n", static_cast<unsigned long long>(r.actions),
               static_cast<unsigned long long>(r.versions_seen), static_cast<unsigned long long>(r.timings));
  EXPECT_GT(r.actions, 1000u);
  EXPECT_GT(r.versions_seen, 500u) << "the swapper must have swapped many times";
  EXPECT_EQ(r.mismatches, 0u) << "an action differs from what its version computes";
  EXPECT_EQ(r.version_regressions, 0u);
  EXPECT_GT(r.timings, 1000u);
}

}  // namespace
}  // namespace fuzzyrl::controller
