#pragma once
// Real-time thread plumbing: the clock, thread settings (mlockall, SCHED_FIFO, CPU
// affinity, timer slack) with a report line for each, and the fixed-rate loop on
// absolute deadlines.
//
// Thread contract: apply_thread_settings() acts on the calling thread (mlockall on
// the process); call it on the thread to be tuned before its loop starts. It is not
// real-time safe (it may allocate report strings). PeriodicLoop::run() is the RT
// loop: its own code makes only clock_gettime (vDSO) and clock_nanosleep calls.
#include <atomic>
#include <cstdint>
#include <ctime>
#include <string>
#include <vector>

#include "rt_controller/controller/samples.hpp"
#include "rt_controller/controller/spsc_ring.hpp"

namespace fuzzyrl::controller {

// CLOCK_MONOTONIC in nanoseconds (the clock every stamp of the project uses).
inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct ThreadSettings {
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE), process-wide
  int fifo_priority = 0;    // SCHED_FIFO priority 1..99; 0 keeps normal scheduling
  int cpu = -1;             // pin to this CPU; -1 leaves affinity alone
  bool fine_timer_slack = true;  // PR_SET_TIMERSLACK 1 ns (the default 50 us sets the floor)
};

// What was applied: one human-readable line per setting, saying when it was refused.
struct SettingsReport {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  bool fine_slack = false;
  std::vector<std::string> lines;
};

SettingsReport apply_thread_settings(const ThreadSettings& settings);

// Fixed-rate loop on absolute CLOCK_MONOTONIC deadlines. After each cycle, if the
// cycle ended after the next deadline, that deadline (and any later ones already
// past) is skipped and counted as missed: the loop never bursts to catch up.
class PeriodicLoop {
 public:
  static constexpr std::size_t kTimingRingCapacity = 8192;

  explicit PeriodicLoop(std::int64_t period_ns) : period_ns_(period_ns) {}

  // Runs `cycle(deadline_ns, wake_ns)` once per period until `stop` is set or
  // `max_cycles` (> 0) cycles ran. Timing records go to the timing ring (dropped and
  // counted when full). `cycle` must be real-time safe.
  // Deadlines fall on whole multiples of the period of CLOCK_MONOTONIC, so another
  // thread or process on this host can phase its work against them (a plant
  // publishing just before the controller's deadline, see first_deadline()).
  template <typename Cycle>
  void run(const std::atomic<bool>& stop, Cycle&& cycle, std::uint64_t max_cycles = 0) noexcept {
    std::int64_t next = first_deadline(monotonic_ns(), period_ns_);
    std::uint64_t n = 0;
    while (!stop.load(std::memory_order_relaxed) && (max_cycles == 0 || n < max_cycles)) {
      sleep_until(next);
      const std::int64_t wake = monotonic_ns();
      cycle(next, wake);
      const std::int64_t end = monotonic_ns();
      CycleTiming t{next, wake, end, 0};
      next += period_ns_;
      if (end > next) {
        const std::int64_t skipped = (end - next) / period_ns_ + 1;
        next += skipped * period_ns_;
        t.missed = static_cast<std::uint32_t>(skipped);
        misses_.fetch_add(static_cast<std::uint64_t>(skipped), std::memory_order_relaxed);
      }
      if (!timings_.try_push(t)) timings_dropped_.fetch_add(1, std::memory_order_relaxed);
      cycles_.fetch_add(1, std::memory_order_relaxed);
      ++n;
    }
  }

  // The first whole multiple of `period_ns` after `now_ns`.
  static std::int64_t first_deadline(std::int64_t now_ns, std::int64_t period_ns) noexcept {
    return (now_ns / period_ns + 1) * period_ns;
  }

  std::int64_t period_ns() const { return period_ns_; }
  // Any thread.
  std::uint64_t misses() const { return misses_.load(std::memory_order_relaxed); }
  std::uint64_t cycles() const { return cycles_.load(std::memory_order_relaxed); }
  std::uint64_t timings_dropped() const { return timings_dropped_.load(std::memory_order_relaxed); }
  // The one statistics thread.
  bool pop_timing(CycleTiming& out) noexcept { return timings_.try_pop(out); }

 private:
  static void sleep_until(std::int64_t deadline_ns) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
      // EINTR: a signal arrived; sleep again to the same absolute deadline.
    }
  }

  std::int64_t period_ns_;
  std::atomic<std::uint64_t> misses_{0};
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> timings_dropped_{0};
  SpscRing<CycleTiming, kTimingRingCapacity> timings_;
};

}  // namespace fuzzyrl::controller
