#pragma once
// ControllerCore: everything one controller cycle touches, with no clock, no thread
// and no DDS in it, so that tests drive cycle() directly.
//
// A cycle: take up an offered policy (cycle boundary) -> read the newest observation
// -> if it is a new sample and finite, advance the history window -> watchdog ->
// evaluate the active policy (single state) or the safe action -> push the action to
// the writer ring (when there is a new observation, or every cycle if configured)
// -> when a shadow policy is installed and the active policy answered, evaluate the
// shadow on the same inputs and record how far its action is from the one sent (its
// action never leaves the core).
//
// The shadow slot is a second PolicySlot with the same hand-over. A shadow whose
// version the active policy reaches (it was promoted, or overtaken) is retired at
// that cycle boundary.
//
// Thread contract:
//  - write_observation(): the one DDS reader thread;
//  - cycle(): the one real-time thread; real-time safe (no allocation, no lock, no
//    syscall except a non-blocking futex wake of the writer thread when it sleeps);
//  - slot()/shadow_slot() offer()/collect(), pop_action(), wait_action(),
//    pop_shadow_record(), counters(): non-RT threads (offer/collect on one thread,
//    the action side on one thread, shadow records on one thread).
// The constructor allocates and throws std::invalid_argument naming the bad option.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "rt_controller/controller/latest_value.hpp"
#include "rt_controller/policy/observation_window.hpp"
#include "rt_controller/controller/policy_slot.hpp"
#include "rt_controller/controller/samples.hpp"
#include "rt_controller/controller/spsc_ring.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::controller {

// A validated, compiled policy ready for the RT thread. Immutable once offered.
struct ActivePolicy {
  policy::CompiledPolicy compiled;
  std::uint64_t version = 0;
  std::int64_t offered_ns = 0;  // when the policy thread offered it
};

struct CoreOptions {
  const policy::PlantSpec* spec = nullptr;  // required
  std::size_t observation_values = 0;       // values per observation step (cart-pole 4, IB 6)
  std::size_t history = 0;                  // window depth in steps; 0: spec->history
  std::int64_t period_ns = 1'000'000;
  int watchdog_periods = 10;                // data older than this many periods: HOLD
  std::vector<double> safe_action;          // one per action; empty: all zero
  bool publish_every_cycle = false;         // false: one action per new observation
  double bumpless_max_step = 0.0;           // > 0: max action change per action after a swap
  int bumpless_actions = 0;                 // how many actions after a swap are rate limited
  // Clock for the shadow evaluation's execution time (CLOCK_MONOTONIC ns, real-time
  // safe); nullptr: not measured (records carry 0).
  std::int64_t (*clock_ns)() noexcept = nullptr;
};

// Counters the RT thread updates (relaxed atomics) and other threads read.
struct CoreCounters {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> hold_entries{0};
  std::atomic<std::uint64_t> stale_cycles{0};          // cycles in HOLD (stale, invalid or no data/policy)
  std::atomic<std::uint64_t> invalid_observations{0};  // NaN/inf samples, never fed to the policy
  std::atomic<std::uint64_t> invalid_actions{0};       // policy produced NaN/inf: safe action sent
  std::atomic<std::uint64_t> actions_dropped{0};       // writer ring full
  std::atomic<std::uint64_t> swaps{0};
  std::atomic<std::uint64_t> active_version{0};
  std::atomic<std::uint64_t> last_swap_version{0};
  std::atomic<std::int64_t> last_swap_ns{0};
  std::atomic<std::uint8_t> state{static_cast<std::uint8_t>(State::kStarting)};
  // The shadow slot: its version (0: empty), when it was taken up, and per version
  // evaluations and non-finite outputs (reset when a new shadow is taken up).
  std::atomic<std::uint64_t> shadow_version{0};
  std::atomic<std::int64_t> shadow_since_ns{0};
  std::atomic<std::uint64_t> shadow_cycles{0};
  std::atomic<std::uint64_t> shadow_nonfinite{0};
  std::atomic<std::uint64_t> shadow_promotions{0};  // shadows whose version became the active one
  std::atomic<std::uint64_t> shadow_records_dropped{0};  // shadow ring full: record not kept
};

class ControllerCore {
 public:
  static constexpr std::size_t kActionRingCapacity = 1024;
  static constexpr std::size_t kShadowRingCapacity = 8192;

  explicit ControllerCore(CoreOptions options);
  ControllerCore(const ControllerCore&) = delete;
  ControllerCore& operator=(const ControllerCore&) = delete;

  // DDS reader thread: stores the newest observation (n_values already checked).
  void write_observation(const ObservationSample& sample) noexcept { latest_.write(sample); }

  // RT thread: one cycle at time `now_ns` (CLOCK_MONOTONIC). Returns true when an
  // action was pushed to the writer ring.
  bool cycle(std::int64_t now_ns) noexcept;

  // Policy thread: the hand-over slot, and the shadow slot beside it.
  PolicySlot<ActivePolicy>& slot() { return slot_; }
  PolicySlot<ActivePolicy>& shadow_slot() { return shadow_slot_; }
  // Statistics thread: the next shadow evaluation record, if any.
  bool pop_shadow_record(ShadowRecord& out) noexcept { return shadow_records_.try_pop(out); }

  // Writer thread: next action, if any.
  bool pop_action(ActionSample& out) noexcept { return actions_.try_pop(out); }
  // Writer thread: sleeps until the RT thread has pushed an action since
  // `seen` (a value returned before) or wake_writer() is called. Returns the new value.
  std::uint32_t wait_action(std::uint32_t seen) const noexcept;
  std::uint32_t action_signal() const noexcept { return action_signal_.load(std::memory_order_acquire); }
  // Any thread: wakes the writer (used at shutdown).
  void wake_writer() noexcept;

  const CoreCounters& counters() const { return counters_; }
  const CoreOptions& options() const { return options_; }
  std::size_t action_count() const { return action_count_; }
  std::size_t window_depth() const { return window_.depth(); }

 private:
  // Advances the window with a new observation; false when it is not finite.
  bool accept_observation(const ObservationSample& obs) noexcept;
  // Fills action_ with the active policy's output; false when it is not finite.
  bool evaluate_policy(const ActivePolicy& active) noexcept;
  void set_safe_action() noexcept;
  // Cycle boundary: takes up an offered shadow, retires one the active version reached.
  void update_shadow_slot(std::int64_t now_ns) noexcept;
  // Evaluates the shadow (if any) on the window the active policy just answered and
  // records its difference to the sent action_.
  void evaluate_shadow() noexcept;
  void apply_bumpless_limit() noexcept;
  void push_action(const ObservationSample& obs, std::int64_t now_ns, std::uint64_t version, bool hold) noexcept;

  CoreOptions options_;
  std::size_t action_count_;
  std::array<double, kMaxActionValues> safe_action_{};
  std::int64_t watchdog_ns_;

  LatestValue<ObservationSample> latest_;
  PolicySlot<ActivePolicy> slot_;
  PolicySlot<ActivePolicy> shadow_slot_;
  SpscRing<ActionSample, kActionRingCapacity> actions_;
  SpscRing<ShadowRecord, kShadowRingCapacity> shadow_records_;
  std::atomic<std::uint32_t> action_signal_{0};
  CoreCounters counters_;

  // RT-thread state.
  policy::ObservationWindow window_;
  bool seen_sample_ = false;
  bool have_valid_ = false;
  std::uint64_t last_seq_ = 0;
  std::uint64_t last_episode_ = 0;
  std::int64_t last_valid_ns_ = 0;
  State state_ = State::kStarting;
  std::array<double, kMaxActionValues> action_{};
  std::array<double, kMaxActionValues> previous_action_{};
  std::array<double, kMaxActionValues> shadow_action_{};
  std::array<double, kMaxActionValues> limit_margin_{};  // 0.1 % of each action's range width
  bool have_previous_action_ = false;
  int bumpless_remaining_ = 0;
};

}  // namespace fuzzyrl::controller
