#pragma once
// LatestValue: a triple buffer holding the newest value written by one thread for
// one reader thread. The writer never waits for the reader and the reader always
// gets a complete value (never a torn mix of two writes); values the reader did not
// look at in time are overwritten, which is what a controller wants of sensor data.
//
// Thread contract: one writer thread calls write(), one reader thread calls
// read_latest(); both are real-time safe (one atomic exchange, a copy of T on the
// writer side, no allocation, no lock). Unlike a seqlock, no slot is ever read while
// it is being written, so it is clean under ThreadSanitizer.
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace fuzzyrl::controller {

template <typename T>
class LatestValue {
  static_assert(std::is_nothrow_copy_assignable_v<T>, "T is copied in the hot path and must not throw");

 public:
  LatestValue() = default;
  explicit LatestValue(const T& initial) { slots_.fill(initial); }
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Writer only: publishes a copy of `value`.
  void write(const T& value) noexcept {
    slots_[back_] = value;
    // Hand the filled slot to the middle; take back whatever was there (a slot the
    // reader does not hold). acq_rel: release our writes, acquire the reader's
    // finished reads of the slot we get back.
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndexMask;
  }

  // Reader only: the newest complete value; `*is_new` (if given) says whether it was
  // written since the previous call. The reference stays valid until the next call.
  const T& read_latest(bool* is_new = nullptr) noexcept {
    const bool fresh = (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
    if (fresh) {
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = old & kIndexMask;
    }
    if (is_new != nullptr) *is_new = fresh;
    return slots_[front_];
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;  // the middle slot holds an unread value

  std::array<T, 3> slots_{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;  // writer-owned
  alignas(64) std::uint8_t front_ = 2;  // reader-owned
};

}  // namespace fuzzyrl::controller
