#pragma once
// PolicySlot: hands immutable objects (compiled policies) from a non-real-time
// thread to the real-time thread with one atomic exchange, and returns the replaced
// ones to the non-real-time thread so that they are freed there.
//
//   non-RT: offer(p)  -> pending.exchange(p); a pending one the RT thread never took
//                        comes back to the caller and is freed by it
//   RT:     take_up() -> pending.exchange(nullptr) at a cycle boundary; the previous
//                        active object goes into the retire ring (never deleted here)
//   RT:     retire_active() -> the active object goes into the retire ring, the slot
//                        is empty (the shadow slot, when its candidate was promoted)
//   non-RT: collect() -> pops and frees retired objects
//
// Whoever obtains a pointer from an exchange owns it, so no object is ever seen
// half-published or freed while in use. Thread contract: offer()/collect() on one
// non-RT thread (the same one); take_up()/retire_active()/active() on the RT thread only, real-time
// safe (no allocation, no lock, no free). The destructor frees everything; call it
// only when both threads have stopped.
#include <atomic>
#include <cstddef>
#include <memory>

#include "rt_controller/controller/spsc_ring.hpp"

namespace fuzzyrl::controller {

template <typename T>
class PolicySlot {
 public:
  PolicySlot() = default;
  PolicySlot(const PolicySlot&) = delete;
  PolicySlot& operator=(const PolicySlot&) = delete;
  ~PolicySlot() {
    delete pending_.exchange(nullptr);
    delete active_;
    T* p = nullptr;
    while (retired_.try_pop(p)) delete p;
  }

  // Non-RT: makes `next` the object the RT thread takes up at its next cycle
  // boundary. Returns the previously offered object if the RT thread had not taken
  // it yet (the caller frees it, off the RT thread).
  std::unique_ptr<T> offer(std::unique_ptr<T> next) {
    return std::unique_ptr<T>(pending_.exchange(next.release(), std::memory_order_acq_rel));
  }

  // Non-RT: frees the objects the RT thread has retired; returns how many.
  std::size_t collect() {
    std::size_t n = 0;
    T* p = nullptr;
    while (retired_.try_pop(p)) {
      delete p;
      ++n;
    }
    return n;
  }

  // RT: takes up the offered object if there is one; true when the active one
  // changed. When the retire ring is full (the non-RT side has not collected for
  // kRetireCapacity swaps) the swap waits for a later cycle instead of freeing here.
  bool take_up() noexcept {
    if (pending_.load(std::memory_order_relaxed) == nullptr) return false;
    if (retired_.full()) return false;
    T* next = pending_.exchange(nullptr, std::memory_order_acq_rel);
    if (next == nullptr) return false;
    if (active_ != nullptr) retired_.try_push(active_);  // cannot fail: checked not full, one producer
    active_ = next;
    return true;
  }

  // RT: retires the active object without a successor (the slot is then empty until
  // the next offer is taken up); false when there is none or the retire ring is full
  // (try again at a later cycle).
  bool retire_active() noexcept {
    if (active_ == nullptr || retired_.full()) return false;
    retired_.try_push(active_);  // cannot fail: checked not full, one producer
    active_ = nullptr;
    return true;
  }

  // RT: the active object, or nullptr before the first one is taken up.
  const T* active() const noexcept { return active_; }

  static constexpr std::size_t kRetireCapacity = 64;

 private:
  std::atomic<T*> pending_{nullptr};
  T* active_ = nullptr;  // RT-owned
  SpscRing<T*, kRetireCapacity> retired_;
};

}  // namespace fuzzyrl::controller
