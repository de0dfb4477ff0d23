#pragma once
// SpscRing: a bounded, lock-free single-producer single-consumer ring.
//
// Thread contract: exactly one producer thread calls try_push(), exactly one consumer
// thread calls try_pop(); both are real-time safe (no allocation, no lock, no
// syscall, wait-free). size()/empty()/full() may be called by either side and are
// exact for the caller's own side only. Storage is inline (sized at compile time), so
// constructing the ring is the only allocation it ever causes.
#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <type_traits>

namespace fuzzyrl::controller {

// Separates producer and consumer indices so the two threads do not share a line.
inline constexpr std::size_t kCacheLine = 64;

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");
  static_assert(std::is_nothrow_copy_assignable_v<T>, "T is copied in the hot path and must not throw");

 public:
  SpscRing() = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  static constexpr std::size_t capacity() { return Capacity; }

  // Producer only. False (and nothing written) when the ring is full.
  bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == Capacity) return false;
    }
    slots_[head & (Capacity - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when the ring is empty.
  bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  bool empty() const noexcept { return size() == 0; }
  bool full() const noexcept { return size() >= Capacity; }

 private:
  // Producer-owned line: its index and its cached view of the consumer's index.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;
  // Consumer-owned line.
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;
  alignas(kCacheLine) std::array<T, Capacity> slots_{};
};

}  // namespace fuzzyrl::controller
