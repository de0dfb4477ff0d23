// Real-time properties of the cart-pole: step() allocates nothing (neither through
// operator new nor through Bullet's own allocator), and independent states step on
// threads with results identical to stepping them one after the other.
#include <gtest/gtest.h>

#include <LinearMath/btAlignedAllocator.h>
#include <array>
#include <thread>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "tests/support/alloc_guard.hpp"

namespace fuzzyrl::plants {
namespace {

TEST(PlantsCartpoleRealtime, StepDoesNotAllocateAfterWarmUp) {
  using test_support::AllocationGuard;
  using test_support::AllocationScope;
  // Bullet allocates through btAlignedAlloc (malloc underneath): route it through the
  // counter as well (the sanitizer builds do not count malloc itself). Both default and
  // custom functions are malloc/free, so blocks allocated before the switch are freed
  // correctly after it.
  btAlignedAllocSetCustom(test_support::counting_malloc, test_support::counting_free);
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.reset(*state, 11);
  std::array<double, 4> obs{};
  // Only this thread's allocations count (gtest's own threads, if any, do not disturb it).
  const AllocationGuard guard(AllocationScope::kThisThread);
  long refused = 0;
  for (int i = 0; i < 5000; ++i) {
    const double force = (i % 7 - 3) * 11.0;  // includes clipped values
    const StepResult r = plant.step(*state, std::span<const double>(&force, 1), obs);
    if (r.status != StepStatus::kOk) ++refused;
    plant.observe(*state, obs);
    plant.get_full_state(*state, obs);
  }
  const long during_steps = guard.allocations();
  EXPECT_EQ(refused, 0);
  EXPECT_EQ(during_steps, 0) << "allocations during 5000 steps";
  // The counter works: a state does allocate.
  const AllocationGuard making_a_state(AllocationScope::kThisThread);
  auto another = plant.make_state();
  EXPECT_GT(making_a_state.allocations(), 0);
}

// Runs `steps` steps of trajectory `index` and returns every observation.
std::vector<double> run_trajectory(const CartPolePlant& plant, int index, int steps) {
  auto state = plant.make_state();
  plant.reset(*state, static_cast<std::uint64_t>(index) + 100);
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(steps) * 4);
  std::array<double, 4> obs{};
  for (int i = 0; i < steps; ++i) {
    const double force = 30.0 * std::sin(0.37 * i + index);
    plant.step(*state, std::span<const double>(&force, 1), obs);
    out.insert(out.end(), obs.begin(), obs.end());
  }
  return out;
}

TEST(PlantsCartpoleRealtime, IndependentStatesOnThreadsMatchSequential) {
  const CartPolePlant plant;  // one shared immutable plant
  constexpr int kTrajectories = 8;
  constexpr int kSteps = 150;
  std::vector<std::vector<double>> sequential(kTrajectories), parallel(kTrajectories);
  for (int t = 0; t < kTrajectories; ++t) sequential[t] = run_trajectory(plant, t, kSteps);
  std::vector<std::thread> threads;
  for (int t = 0; t < kTrajectories; ++t) {
    threads.emplace_back([&, t] { parallel[t] = run_trajectory(plant, t, kSteps); });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kTrajectories; ++t) EXPECT_EQ(parallel[t], sequential[t]) << "trajectory " << t;
}

}  // namespace
}  // namespace fuzzyrl::plants
