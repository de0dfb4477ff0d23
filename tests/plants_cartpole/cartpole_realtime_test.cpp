// Real-time properties of the cart-pole: step() allocates nothing (neither through
// operator new nor through Bullet's own allocator), and independent states step on
// threads with results identical to stepping them one after the other.
#include <gtest/gtest.h>

#include <LinearMath/btAlignedAllocator.h>
#include <array>
#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"

namespace {

// Counting is switched on only around the measured loop, and only counts the
// thread that switched it on (gtest's own threads, if any, do not disturb it).
thread_local bool t_counting = false;
std::atomic<long> g_allocations{0};

void note_allocation() {
  if (t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

void* counting_malloc(std::size_t size) {
  note_allocation();
  return std::malloc(size);
}
void counting_free(void* p) { std::free(p); }

}  // namespace

// Replaced global allocation functions (Drake's limit-malloc idea).
void* operator new(std::size_t size) {
  note_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace fuzzyrl::plants {
namespace {

TEST(PlantsCartpoleRealtime, StepDoesNotAllocateAfterWarmUp) {
  // Bullet allocates through btAlignedAlloc (malloc underneath): route it through the
  // counter as well. Both default and custom functions are malloc/free, so blocks
  // allocated before the switch are freed correctly after it.
  btAlignedAllocSetCustom(counting_malloc, counting_free);
  CartPolePlant plant;
  auto state = plant.make_state();
  plant.reset(*state, 11);
  std::array<double, 4> obs{};
  g_allocations = 0;
  t_counting = true;
  long refused = 0;
  for (int i = 0; i < 5000; ++i) {
    const double force = (i % 7 - 3) * 11.0;  // includes clipped values
    const StepResult r = plant.step(*state, std::span<const double>(&force, 1), obs);
    if (r.status != StepStatus::kOk) ++refused;
    plant.observe(*state, obs);
    plant.get_full_state(*state, obs);
  }
  t_counting = false;
  EXPECT_EQ(refused, 0);
  EXPECT_EQ(g_allocations.load(), 0) << "allocations during 5000 steps";
  // The counter works: a state does allocate.
  t_counting = true;
  auto another = plant.make_state();
  t_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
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
