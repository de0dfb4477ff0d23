#pragma once
// ObservationWindow: the last `depth` plant observations, laid out as the policy
// runtime expects its lagged inputs: inputs[n * k + j] = value j of the observation
// k steps back (k = 0 newest). For the IB (n = 6, depth 30) this is v@k, g@k, h@k,
// p@k, c@k, f@k at 6k + j; for the cart-pole (n = 4, depth 1) the state itself.
//
// The window advances per plant observation, not per controller cycle. Until it has
// seen `depth` observations the missing older steps repeat the oldest one seen (a
// plant that was at rest before it started).
//
// Thread contract: owned by the real-time thread; push()/reset()/inputs() are
// real-time safe (storage sized in the constructor, which allocates).
#include <algorithm>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace fuzzyrl::policy {

class ObservationWindow {
 public:
  // `values_per_step` observation values per step, `depth` steps, `input_count`
  // entries in the input vector (>= values_per_step * depth; any rest stays 0).
  ObservationWindow(std::size_t values_per_step, std::size_t depth, std::size_t input_count)
      : n_(values_per_step), depth_(depth), inputs_(input_count, 0.0) {
    if (n_ == 0 || depth_ == 0) throw std::invalid_argument("observation window needs at least one value and one step");
    if (input_count < n_ * depth_) {
      throw std::invalid_argument("observation window of " + std::to_string(depth_) + " steps x " +
                                  std::to_string(n_) + " values does not fit " + std::to_string(input_count) +
                                  " policy inputs");
    }
  }

  // Shifts every step one lag back and stores `values` (n values) as lag 0.
  void push(std::span<const double> values) noexcept {
    // Filled steps move back by one; the shift is at most 180 doubles (IB).
    const std::size_t keep = std::min(count_, depth_ - 1);
    std::copy_backward(inputs_.begin(), inputs_.begin() + static_cast<std::ptrdiff_t>(keep * n_),
                       inputs_.begin() + static_cast<std::ptrdiff_t>((keep + 1) * n_));
    std::copy_n(values.begin(), n_, inputs_.begin());
    count_ = std::min(count_ + 1, depth_);
    // Steps not seen yet repeat the oldest one.
    for (std::size_t k = count_; k < depth_; ++k) {
      std::copy_n(inputs_.begin() + static_cast<std::ptrdiff_t>((count_ - 1) * n_), n_,
                  inputs_.begin() + static_cast<std::ptrdiff_t>(k * n_));
    }
  }

  // Forgets every step (a new episode started).
  void reset() noexcept {
    count_ = 0;
    std::fill(inputs_.begin(), inputs_.end(), 0.0);
  }

  std::span<const double> inputs() const noexcept { return inputs_; }
  std::size_t filled() const noexcept { return count_; }
  std::size_t depth() const noexcept { return depth_; }

 private:
  std::size_t n_;
  std::size_t depth_;
  std::size_t count_ = 0;
  std::vector<double> inputs_;
};

}  // namespace fuzzyrl::policy
