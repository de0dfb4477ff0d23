#pragma once
// Bounded waits: every wait of a test has a deadline (CONTRIBUTING.md), and a test
// asserts what happened, never how long it took.
#include <chrono>
#include <thread>

namespace fuzzyrl::test_support {

// Polls `done` every `poll` until it returns true or `timeout` has passed, and then
// once more; returns its last answer.
template <class Predicate>
bool wait_until(Predicate&& done, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll = std::chrono::milliseconds(2)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(poll);
  }
  return done();
}

}  // namespace fuzzyrl::test_support
