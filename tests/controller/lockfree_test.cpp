// Lock-free pieces: SPSC ring, latest-value triple buffer, policy slot, window, histogram.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "rt_controller/policy/histogram.hpp"
#include "rt_controller/controller/latest_value.hpp"
#include "rt_controller/policy/observation_window.hpp"
#include "rt_controller/controller/policy_slot.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "rt_controller/controller/spsc_ring.hpp"

namespace fuzzyrl::controller {
namespace {

TEST(ControllerSpscRing, FifoOrderAndFullEmpty) {
  SpscRing<int, 4> ring;
  int v = 0;
  EXPECT_FALSE(ring.try_pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_TRUE(ring.full());
  EXPECT_FALSE(ring.try_push(99));
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_TRUE(ring.empty());
}

TEST(ControllerSpscRing, TwoThreadsLoseAndReorderNothing) {
  SpscRing<std::uint64_t, 64> ring;
  constexpr std::uint64_t kN = 200'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!ring.try_push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0, v = 0;
  while (expected < kN) {
    if (ring.try_pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
}

struct Wide {
  std::uint64_t a = 0, b = 0, c = 0, d = 0;
};

TEST(ControllerLatestValue, ReaderSeesNewestAndNewFlag) {
  LatestValue<int> lv(0);
  bool fresh = true;
  EXPECT_EQ(lv.read_latest(&fresh), 0);
  EXPECT_FALSE(fresh);
  lv.write(1);
  lv.write(2);
  EXPECT_EQ(lv.read_latest(&fresh), 2);
  EXPECT_TRUE(fresh);
  EXPECT_EQ(lv.read_latest(&fresh), 2);
  EXPECT_FALSE(fresh);
}

TEST(ControllerLatestValue, NeverTornAndNeverOlderUnderConcurrency) {
  LatestValue<Wide> lv;
  std::atomic<bool> done{false};
  constexpr std::uint64_t kN = 200'000;
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) lv.write(Wide{i, i, i, i});
    done = true;
  });
  std::uint64_t last = 0;
  while (true) {
    const bool finished = done.load();
    const Wide& w = lv.read_latest();
    ASSERT_TRUE(w.a == w.b && w.b == w.c && w.c == w.d) << "torn value";
    ASSERT_GE(w.a, last) << "went back in time";
    last = w.a;
    if (finished && last == kN) break;
    if (finished && lv.read_latest().a == kN) break;
  }
  writer.join();
}

struct Counted {
  explicit Counted(int v, std::atomic<int>* live) : value(v), live_(live) { ++*live_; }
  ~Counted() { --*live_; }
  int value;
  std::atomic<int>* live_;
};

TEST(ControllerPolicySlot, TakeUpRetireCollectAndReplaceUntaken) {
  std::atomic<int> live{0};
  {
    PolicySlot<Counted> slot;
    EXPECT_EQ(slot.active(), nullptr);
    EXPECT_FALSE(slot.take_up());
    EXPECT_EQ(slot.offer(std::make_unique<Counted>(1, &live)), nullptr);
    // Offered again before the RT side took it: the untaken one comes back.
    auto displaced = slot.offer(std::make_unique<Counted>(2, &live));
    ASSERT_NE(displaced, nullptr);
    EXPECT_EQ(displaced->value, 1);
    displaced.reset();
    EXPECT_TRUE(slot.take_up());
    EXPECT_EQ(slot.active()->value, 2);
    slot.offer(std::make_unique<Counted>(3, &live));
    EXPECT_TRUE(slot.take_up());
    EXPECT_EQ(slot.active()->value, 3);
    EXPECT_EQ(live.load(), 2);  // active 3 + retired 2, not freed by the RT side
    EXPECT_EQ(slot.collect(), 1u);
    EXPECT_EQ(live.load(), 1);
    slot.offer(std::make_unique<Counted>(4, &live));
  }
  EXPECT_EQ(live.load(), 0) << "destructor frees active, pending and retired";
}

TEST(ControllerPolicySlot, FullRetireRingDefersTheSwapInsteadOfFreeing) {
  std::atomic<int> live{0};
  PolicySlot<Counted> slot;
  int next = 0;
  slot.offer(std::make_unique<Counted>(next++, &live));
  ASSERT_TRUE(slot.take_up());
  for (std::size_t i = 0; i < PolicySlot<Counted>::kRetireCapacity; ++i) {
    slot.offer(std::make_unique<Counted>(next++, &live));
    ASSERT_TRUE(slot.take_up());
  }
  slot.offer(std::make_unique<Counted>(next++, &live));
  EXPECT_FALSE(slot.take_up()) << "retire ring full: the swap must wait";
  EXPECT_EQ(slot.collect(), PolicySlot<Counted>::kRetireCapacity);
  EXPECT_TRUE(slot.take_up());
  EXPECT_EQ(slot.active()->value, next - 1);
}

TEST(ControllerObservationWindow, LagLayoutAndRepeatOldest) {
  policy::ObservationWindow w(2, 3, 6);
  const double a[2] = {1, 2}, b[2] = {3, 4}, c[2] = {5, 6}, d[2] = {7, 8};
  w.push(a);
  EXPECT_EQ(std::vector<double>(w.inputs().begin(), w.inputs().end()), (std::vector<double>{1, 2, 1, 2, 1, 2}));
  w.push(b);
  EXPECT_EQ(std::vector<double>(w.inputs().begin(), w.inputs().end()), (std::vector<double>{3, 4, 1, 2, 1, 2}));
  w.push(c);
  w.push(d);
  EXPECT_EQ(std::vector<double>(w.inputs().begin(), w.inputs().end()), (std::vector<double>{7, 8, 5, 6, 3, 4}));
  w.reset();
  EXPECT_EQ(w.filled(), 0u);
  w.push(a);
  EXPECT_EQ(std::vector<double>(w.inputs().begin(), w.inputs().end()), (std::vector<double>{1, 2, 1, 2, 1, 2}));
  EXPECT_THROW(policy::ObservationWindow(6, 30, 179), std::invalid_argument);
}

TEST(ControllerHistogram, QuantilesWithinBucketError) {
  policy::Histogram h;
  EXPECT_EQ(h.quantile(0.5), 0u);
  for (int i = 1; i <= 10000; ++i) h.add(i * 1000);  // 1 us .. 10 ms
  EXPECT_EQ(h.count(), 10000u);
  EXPECT_EQ(h.max(), 10'000'000u);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.5)), 5e6, 5e6 * 0.07);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.99)), 9.9e6, 9.9e6 * 0.07);
  EXPECT_EQ(h.quantile(1.0), 10'000'000u);
  h.add(-5);  // negative lateness counts as 0
  EXPECT_EQ(h.quantile(0.0), 0u);
}

// WakeSignal: a wait returns false at its absolute deadline when nothing was posted,
// true (at once) when a post came after the value was read, and a post from another
// thread wakes a waiter whose deadline is far away. Outcomes only, no durations.
TEST(ControllerWakeSignal, TimesOutSeesEarlierPostsAndWakesAWaiter) {
  WakeSignal s;
  const std::uint32_t v0 = s.value();
  EXPECT_FALSE(s.wait_until(v0, monotonic_ns() + 1'000'000)) << "nothing posted: the deadline ends the wait";
  EXPECT_FALSE(s.wait_until(v0, monotonic_ns() - 1)) << "a deadline in the past returns at once";
  s.post(123);
  EXPECT_TRUE(s.wait_until(v0, monotonic_ns() + 60'000'000'000)) << "posted after v0 was read: no sleep";
  EXPECT_EQ(s.last_post_ns(), 123);
  const std::uint32_t v1 = s.value();
  EXPECT_NE(v1, v0);
  std::atomic<bool> woke{false};
  std::thread waiter([&] { woke = s.wait_until(v1, monotonic_ns() + 60'000'000'000); });
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  s.post(456);
  waiter.join();  // bounded by the post (the 60-s deadline is only a safety net)
  EXPECT_TRUE(woke.load());
}

// A deadline the kernel refuses (EINVAL: a negative tv_nsec) must not spin the RT
// thread: sleep_until() returns at once and the loop runs on, counting it. Before the
// fix every non-zero result was retried, so this test's thread never returned.
TEST(ControllerPeriodicLoop, ARefusedDeadlineReturnsInsteadOfSpinning) {
  std::atomic<int> result{-1};
  std::thread sleeper([&] { result = PeriodicLoop::sleep_until(-1) ? 1 : 0; });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (result.load() < 0 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (result.load() < 0) {
    sleeper.detach();  // spinning forever: the bug
    FAIL() << "sleep_until(-1) did not return within 5 s";
  }
  sleeper.join();
  EXPECT_EQ(result.load(), 0);
  // A deadline already past is no error: it returns at once, true.
  EXPECT_TRUE(PeriodicLoop::sleep_until(1));
  PeriodicLoop loop(1'000'000);
  std::atomic<bool> stop{false};
  loop.run(stop, [](std::int64_t, std::int64_t) {}, 3);
  EXPECT_EQ(loop.cycles(), 3U);
  EXPECT_EQ(loop.sleep_errors(), 0U);
  // The observation-triggered loop's futex wait: the same for a refused timeout.
  WakeSignal signal;
  std::atomic<int> waited{-1};
  std::thread waiter([&] { waited = signal.wait_until(signal.value(), -1) ? 1 : 0; });
  const auto give_up_wait = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (waited.load() < 0 && std::chrono::steady_clock::now() < give_up_wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (waited.load() < 0) {
    waiter.detach();
    FAIL() << "wait_until(seen, -1) did not return within 5 s";
  }
  waiter.join();
  EXPECT_EQ(waited.load(), 0);
}

}  // namespace
}  // namespace fuzzyrl::controller
