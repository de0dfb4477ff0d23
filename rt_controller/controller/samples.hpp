#pragma once
// Plain records that cross thread boundaries inside the controller (no DDS types:
// the real-time core does not depend on the middleware). All trivially copyable.
#include <array>
#include <cstdint>

namespace fuzzyrl::controller {

inline constexpr std::size_t kMaxObservationValues = 8;  // = msg::kMaxObservationValues
inline constexpr std::size_t kMaxActionValues = 4;       // = msg::kMaxActionValues

// Observation as the DDS reader thread hands it to the real-time thread. The reader
// has already checked plant id and n_values; the values may still be NaN/inf.
struct ObservationSample {
  std::uint64_t seq = 0;
  std::uint64_t episode = 0;
  std::int64_t stamp_ns = 0;     // publisher's CLOCK_MONOTONIC stamp
  std::int64_t received_ns = 0;  // when the reader thread stored it
  std::uint32_t n_values = 0;
  bool valid = false;            // false only for the never-written initial value
  std::array<double, kMaxObservationValues> values{};
};

// Action as the real-time thread hands it to the DDS writer thread.
struct ActionSample {
  std::uint64_t obs_seq = 0;
  std::int64_t obs_stamp_ns = 0;
  std::int64_t obs_received_ns = 0;  // for latency breakdowns in the benchmark
  std::int64_t cycle_wake_ns = 0;    // when the cycle that computed it woke
  std::int64_t stamp_ns = 0;         // when it was computed
  std::uint64_t policy_version = 0;  // 0: safe action, no policy
  std::uint32_t n_values = 0;
  bool hold = false;
  std::array<double, kMaxActionValues> values{};
};

// One controller cycle's timing, from the loop to the statistics thread.
struct CycleTiming {
  std::int64_t deadline_ns = 0;
  std::int64_t wake_ns = 0;
  std::int64_t end_ns = 0;
  std::uint32_t missed = 0;  // deadlines skipped after this cycle
  std::uint8_t trigger = 0;  // 0: deadline (timer), 1: observation posted (deadline_ns = post time)
};

// One evaluation of the shadow policy, from the real-time thread to the statistics
// thread (the shadow's figures in the status are built from these).
struct ShadowRecord {
  std::uint64_t version = 0;
  double diff = 0.0;          // max over actions of |shadow - active| (action units); 0 when non-finite
  std::int64_t exec_ns = 0;   // the shadow evaluation alone
  bool at_limit = false;      // an action within 0.1 % of the range width of its limit
  bool nonfinite = false;     // an action was NaN or inf
};

// Controller states; the numbers are those of msg::ControllerState.
enum class State : std::uint8_t { kStarting = 0, kRunning = 1, kHold = 2 };

}  // namespace fuzzyrl::controller
