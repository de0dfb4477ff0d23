// The real-time path never allocates: allocations and frees are counted while the cycle
// runs (tests/support/alloc_guard.hpp; the Drake limit-malloc idea). 10,000 cycles after
// warm-up, with new observations, policy swaps and HOLD/RUNNING transitions.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tests/controller/test_util.hpp"
#include "tests/support/alloc_guard.hpp"

namespace fuzzyrl::controller {
namespace {

using test_support::AllocationGuard;

TEST(ControllerAlloc, CounterSeesAllocations) {
  // The counter itself works: an allocation under the guard is seen.
  long seen = 0;
  {
    const AllocationGuard g;
    auto* v = new std::vector<int>(10);
    test_support::escape(v);  // the compiler may not drop the pair
    delete v;
    seen = g.allocations();
  }
  EXPECT_GE(seen, 2);
}

// With `with_shadow`, the next active version first runs in the shadow slot for 150
// cycles of each 500 and is then promoted (the shadow retired at that boundary).
void run_cycles(const CoreOptions& options, std::vector<policy::Policy> policies,
                const std::function<ObservationSample(std::uint64_t)>& make_obs, bool with_shadow = false) {
  ControllerCore core(options);
  // Compiled before counting: building a policy allocates, swapping it in must not.
  std::vector<std::unique_ptr<ActivePolicy>> ready, shadows;
  for (const auto& p : policies) ready.push_back(test::make_active(p));
  for (const auto& p : policies) shadows.push_back(with_shadow ? test::make_active(p) : nullptr);
  std::size_t next_policy = 0;
  core.slot().offer(std::move(ready[next_policy++]));
  std::int64_t t = 0;
  ActionSample a;
  ShadowRecord r;
  long allocations = 0, frees = 0;  // in the counted cycles
  auto step = [&](std::uint64_t i, bool counted) {
    // Every third cycle a new observation; every 500 a swap; a gap of 20 cycles
    // without data every 2000 (HOLD and back).
    const bool gap = (i % 2000) >= 1980;
    if (!gap && i % 3 == 0) core.write_observation(make_obs(i / 3 + 1));
    if (with_shadow && i % 500 == 100 && next_policy < shadows.size()) {
      core.shadow_slot().offer(std::move(shadows[next_policy]));
    }
    if (i % 500 == 250 && next_policy < ready.size()) core.slot().offer(std::move(ready[next_policy++]));
    if (counted) {
      const AllocationGuard g;  // the cycle only, not the test's own draining below
      core.cycle(t += options.period_ns);
      allocations += g.allocations();
      frees += g.frees();
    } else {
      core.cycle(t += options.period_ns);
    }
    while (core.pop_action(a)) {
    }
    while (core.pop_shadow_record(r)) {
    }
    core.slot().collect();
    core.shadow_slot().collect();
  };
  for (std::uint64_t i = 0; i < 1000; ++i) step(i, false);  // warm-up
  for (std::uint64_t i = 1000; i < 11000; ++i) step(i, true);
  EXPECT_EQ(allocations, 0) << "allocations in 10,000 cycles";
  EXPECT_EQ(frees, 0) << "frees in 10,000 cycles";
  EXPECT_GE(core.counters().swaps.load(), 10u) << "swaps happened while counting";
  EXPECT_GE(core.counters().hold_entries.load(), 3u) << "HOLD was entered while counting";
  if (with_shadow) {
    EXPECT_GE(core.counters().shadow_promotions.load(), 10u) << "shadows were promoted while counting";
    EXPECT_GT(core.counters().shadow_cycles.load(), 0u);
  }
}

TEST(ControllerAlloc, CartpoleCyclesAllocateNothing) {
  std::vector<policy::Policy> policies;
  for (std::uint64_t v = 1; v <= 30; ++v) policies.push_back(test::random_cartpole(v, v));
  run_cycles(test::cartpole_options(), policies, [](std::uint64_t s) { return test::cartpole_obs(s); });
}

TEST(ControllerAlloc, CyclesWithAShadowPolicyAllocateNothing) {
  std::vector<policy::Policy> policies;
  for (std::uint64_t v = 1; v <= 30; ++v) policies.push_back(test::random_cartpole(v, v));
  run_cycles(test::cartpole_options(), policies, [](std::uint64_t s) { return test::cartpole_obs(s); }, true);
}

TEST(ControllerAlloc, IbCyclesWithFullWindowAndShadowAllocateNothing) {
  CoreOptions o;
  o.spec = &policy::ib_spec();
  o.observation_values = 6;
  o.period_ns = 1'000'000;
  o.watchdog_periods = 10;
  std::vector<policy::Policy> policies;
  for (std::uint64_t v = 1; v <= 30; ++v) {
    policy::RandomPolicyOptions ro;
    ro.version = v;
    ro.rules_per_base = 4;
    ro.inputs_per_rule = 12;  // drawn from all 180 lagged inputs
    policies.push_back(policy::random_policy(policy::ib_spec(), v, ro));
  }
  run_cycles(o, policies, [](std::uint64_t s) {
    ObservationSample obs;
    obs.seq = s;
    obs.n_values = 6;
    obs.valid = true;
    for (std::size_t j = 0; j < 6; ++j) obs.values[j] = 10.0 * static_cast<double>(j) + 0.01 * static_cast<double>(s % 100);
    return obs;
  }, /*with_shadow=*/true);
}

TEST(ControllerAlloc, PeriodicLoopAllocatesNothing) {
  ControllerCore core(test::cartpole_options(100'000));
  core.slot().offer(test::make_active(test::random_cartpole(1, 1)));
  PeriodicLoop loop(100'000);  // 10 kHz, 300 cycles of the real loop
  std::atomic<bool> stop{false};
  std::uint64_t n = 0;
  loop.run(stop, [&](std::int64_t, std::int64_t wake) { core.cycle(wake); }, 50);  // warm-up
  {
    const AllocationGuard g;
    loop.run(
        stop,
        [&](std::int64_t, std::int64_t wake) {
          if (++n % 2 == 0) core.write_observation(test::cartpole_obs(n));
          core.cycle(wake);
        },
        300);
    const long allocations = g.allocations();
    EXPECT_EQ(allocations, 0);
  }
  EXPECT_EQ(loop.cycles(), 350u);
}

// The observation-triggered loop (futex wait with an absolute timeout) on the RT side
// and the poster (write + WakeSignal::post) on the reader side allocate nothing
// either. The poster pauses now and then so that timeout cycles (and the watchdog)
// run under the counter too. Counting is process-wide, so both threads are covered.
TEST(ControllerAlloc, ObservationTriggeredLoopAllocatesNothing) {
  ControllerCore core(test::cartpole_options(1'000'000));
  core.slot().offer(test::make_active(test::random_cartpole(1, 1)));
  PeriodicLoop loop(1'000'000);
  WakeSignal signal;
  std::atomic<bool> stop{false}, poster_stop{false};
  std::thread poster([&] {  // created before counting: starting a thread allocates
    std::uint64_t seq = 0;
    while (!poster_stop.load()) {
      for (int i = 0; i < 20 && !poster_stop.load(); ++i) {
        core.write_observation(test::cartpole_obs(++seq));
        signal.post(monotonic_ns());
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(3));  // a few timeout cycles
    }
  });
  ActionSample a;
  loop.run_triggered(stop, signal, [&](std::int64_t, std::int64_t wake) { core.cycle(wake); }, 50);  // warm-up
  while (core.pop_action(a)) {
  }
  long allocations = 0, frees = 0;
  {
    const AllocationGuard g;  // process-wide: the poster thread counts too
    loop.run_triggered(stop, signal, [&](std::int64_t, std::int64_t wake) { core.cycle(wake); }, 300);
    allocations = g.allocations();
    frees = g.frees();
  }
  poster_stop = true;
  poster.join();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(frees, 0);
  EXPECT_EQ(loop.cycles(), 350u);
  EXPECT_GT(loop.triggered_cycles(), 0u) << "posts must wake the loop";
  std::fprintf(stderr, "cycles woken by a post %llu of %llu\n", static_cast<unsigned long long>(loop.triggered_cycles()),
               static_cast<unsigned long long>(loop.cycles()));
}

}  // namespace
}  // namespace fuzzyrl::controller

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
