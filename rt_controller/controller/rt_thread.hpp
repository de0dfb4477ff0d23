#pragma once
// Real-time thread plumbing: the clock, thread settings (mlockall, SCHED_FIFO, CPU
// affinity, timer slack) with a report line for each, and the fixed-rate loop on
// absolute deadlines.
//
// Thread contract: apply_thread_settings() acts on the calling thread (mlockall on
// the process); call it on the thread to be tuned before its loop starts. It is not
// real-time safe (it may allocate report strings). PeriodicLoop::run() is the RT
// loop: its own code makes only clock_gettime (vDSO) and clock_nanosleep calls.
// PeriodicLoop::run_triggered() is the observation-triggered loop: clock_gettime and
// a FUTEX_WAIT_BITSET with an absolute CLOCK_MONOTONIC timeout (WakeSignal).
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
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

inline timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

// WakeSignal: "an observation arrived" from the DDS reader thread to the RT thread,
// as a 32-bit sequence counter the RT thread sleeps on with a futex.
//
// Why a raw futex and not C++20 std::atomic::wait: atomic::wait (libstdc++: a short
// spin, then a futex wait keyed by the address) has no timeout, and the RT thread
// must wake by itself at the latest one period after its last cycle to run the
// watchdog. FUTEX_WAIT_BITSET takes an *absolute* CLOCK_MONOTONIC deadline, exactly
// like clock_nanosleep(TIMER_ABSTIME), so the timeout does not drift.
// Why it is acceptable on the RT thread: the wait is the loop's one blocking point
// (as clock_nanosleep is in the time-triggered loop); it takes no lock in user space,
// allocates nothing, and a post can never make the RT thread wait for the poster
// (the poster only increments the word and asks the kernel to wake a sleeper).
// The data itself travels through LatestValue; this word only carries the wake-up,
// so a lost or spurious wake costs at most one period, never correctness.
//
// Thread contract: post() from one or more non-RT threads (the DDS listener);
// value()/wait_until() from the one RT thread. Linux only (the project is).
class WakeSignal {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                    std::atomic<std::uint32_t>::is_always_lock_free,
                "the futex word must be a plain lock-free 32-bit atomic");

 public:
  // Poster: after the data was published. `now_ns` is when it was stored (the
  // triggered loop reports wake-up lateness against it). Not real-time: one syscall.
  void post(std::int64_t now_ns) noexcept {
    post_ns_.store(now_ns, std::memory_order_relaxed);
    word_.fetch_add(1, std::memory_order_release);
    // Always wake: a "sleeping" flag would save the syscall on the poster (not RT)
    // at the price of a Dekker-style race; FUTEX_WAKE with no sleeper is cheap.
    syscall(SYS_futex, word_address(), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
  }

  // RT thread: the counter now (load it before reading the data it announces).
  std::uint32_t value() const noexcept { return word_.load(std::memory_order_acquire); }
  std::int64_t last_post_ns() const noexcept { return post_ns_.load(std::memory_order_relaxed); }

  // RT thread: sleeps until the counter differs from `seen` (true) or until the
  // absolute CLOCK_MONOTONIC time `deadline_ns` (false). Spurious wakes and EINTR
  // re-check and sleep again to the same absolute deadline; any other error (EINVAL: a
  // deadline the kernel refuses) returns as a timeout would, never spins.
  bool wait_until(std::uint32_t seen, std::int64_t deadline_ns) noexcept {
    const timespec ts = to_timespec(deadline_ns);
    while (word_.load(std::memory_order_acquire) == seen) {
      // FUTEX_WAIT_BITSET without FUTEX_CLOCK_REALTIME: absolute CLOCK_MONOTONIC timeout.
      const long r = syscall(SYS_futex, word_address(), FUTEX_WAIT_BITSET_PRIVATE, seen, &ts, nullptr,
                             FUTEX_BITSET_MATCH_ANY);
      // 0 (woken), EAGAIN (already changed), EINTR (signal): loop re-checks.
      if (r == -1 && errno != EAGAIN && errno != EINTR) return word_.load(std::memory_order_acquire) != seen;
    }
    return true;
  }

 private:
  std::uint32_t* word_address() noexcept { return reinterpret_cast<std::uint32_t*>(&word_); }

  alignas(64) std::atomic<std::uint32_t> word_{0};
  std::atomic<std::int64_t> post_ns_{0};
};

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
      if (!sleep_until(next)) sleep_errors_.fetch_add(1, std::memory_order_relaxed);
      const std::int64_t wake = monotonic_ns();
      cycle(next, wake);
      const std::int64_t end = monotonic_ns();
      CycleTiming t{next, wake, end, 0, 0};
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

  // Observation-triggered variant: runs `cycle(reference_ns, wake_ns)` each time
  // `signal` is posted, and at the latest one period after the previous cycle's wake
  // (the watchdog timeout; deadlines then continue on the period grid of that wake).
  // For a cycle woken by a post, `reference_ns` is the post time (so wake - reference
  // is the wake-up latency) and `trigger` = 1 in its timing record; for a timeout it
  // is the deadline and `trigger` = 0. Deadline misses are counted for timeout cycles
  // only, with the same skip rule as run(): a post has no deadline to miss.
  // A post that arrives while a cycle runs is not lost: the counter is read before
  // the cycle reads the data, so the next wait returns at once.
  template <typename Cycle>
  void run_triggered(const std::atomic<bool>& stop, WakeSignal& signal, Cycle&& cycle,
                     std::uint64_t max_cycles = 0) noexcept {
    std::int64_t next = first_deadline(monotonic_ns(), period_ns_);
    std::uint32_t seen = signal.value();
    std::uint64_t n = 0;
    while (!stop.load(std::memory_order_relaxed) && (max_cycles == 0 || n < max_cycles)) {
      const bool posted = signal.wait_until(seen, next);
      const std::int64_t wake = monotonic_ns();
      std::int64_t reference = next;
      if (posted) {
        seen = signal.value();
        reference = std::min(signal.last_post_ns(), wake);
      }
      cycle(reference, wake);
      const std::int64_t end = monotonic_ns();
      CycleTiming t{reference, wake, end, 0, posted ? std::uint8_t{1} : std::uint8_t{0}};
      if (posted) {
        next = wake + period_ns_;
      } else {
        next += period_ns_;
        if (end > next) {
          const std::int64_t skipped = (end - next) / period_ns_ + 1;
          next += skipped * period_ns_;
          t.missed = static_cast<std::uint32_t>(skipped);
          misses_.fetch_add(static_cast<std::uint64_t>(skipped), std::memory_order_relaxed);
        }
      }
      if (!timings_.try_push(t)) timings_dropped_.fetch_add(1, std::memory_order_relaxed);
      cycles_.fetch_add(1, std::memory_order_relaxed);
      if (posted) triggered_cycles_.fetch_add(1, std::memory_order_relaxed);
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
  // Cycles of run_triggered() woken by a post (the others were watchdog timeouts).
  std::uint64_t triggered_cycles() const { return triggered_cycles_.load(std::memory_order_relaxed); }
  // Sleeps that failed for another reason than a signal (see sleep_until()).
  std::uint64_t sleep_errors() const { return sleep_errors_.load(std::memory_order_relaxed); }
  // The one statistics thread.
  bool pop_timing(CycleTiming& out) noexcept { return timings_.try_pop(out); }

  // Sleeps to an absolute CLOCK_MONOTONIC deadline. A signal (EINTR) sleeps again to
  // the same deadline; any other error (EINVAL: a deadline the kernel refuses) returns
  // false at once, so the loop runs on and counts it instead of spinning here forever.
  // Real-time safe.
  static bool sleep_until(std::int64_t deadline_ns) noexcept {
    const timespec ts = to_timespec(deadline_ns);
    int r = 0;
    do {
      r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);  // returns the error, not -1
    } while (r == EINTR);
    return r == 0;
  }

 private:

  std::int64_t period_ns_;
  std::atomic<std::uint64_t> misses_{0};
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> timings_dropped_{0};
  std::atomic<std::uint64_t> sleep_errors_{0};
  std::atomic<std::uint64_t> triggered_cycles_{0};
  SpscRing<CycleTiming, kTimingRingCapacity> timings_;
};

}  // namespace fuzzyrl::controller
