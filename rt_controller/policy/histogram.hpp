#pragma once
// Histogram: fixed-size log-linear histogram of non-negative nanosecond values
// (16 sub-buckets per power of two, so a percentile is within ~6% of the exact one),
// for the status topic's percentiles over a whole run without storing samples.
//
// Thread contract: one thread at a time (the statistics thread); add() is real-time
// safe (no allocation), though only non-RT threads use it here.
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

namespace fuzzyrl::policy {

class Histogram {
 public:
  void add(std::int64_t value_ns) noexcept {
    const std::uint64_t v = value_ns < 0 ? 0 : static_cast<std::uint64_t>(value_ns);
    ++counts_[bucket(v)];
    ++count_;
    max_ = std::max(max_, v);
  }

  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t max() const noexcept { return max_; }

  // Value at quantile q in [0, 1] (upper edge of its bucket, capped at the max);
  // 0 when empty.
  std::uint64_t quantile(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      seen += counts_[b];
      if (seen >= rank) return std::min(upper_edge(b), max_);
    }
    return max_;
  }

  void clear() noexcept { *this = Histogram{}; }

 private:
  static constexpr int kSubBits = 4;
  static constexpr std::size_t kSub = 1u << kSubBits;
  static constexpr std::size_t kBuckets = 64 * kSub;

  // Values below 16 get exact buckets; above, 16 buckets per power of two.
  static std::size_t bucket(std::uint64_t v) noexcept {
    if (v < kSub) return static_cast<std::size_t>(v);
    const int e = 63 - std::countl_zero(v);  // >= kSubBits
    const std::uint64_t sub = (v >> (e - kSubBits)) & (kSub - 1);
    return static_cast<std::size_t>(e - kSubBits + 1) * kSub + static_cast<std::size_t>(sub);
  }
  static std::uint64_t upper_edge(std::size_t b) noexcept {
    if (b < kSub) return b;
    const int e = static_cast<int>(b / kSub) + kSubBits - 1;
    const std::uint64_t sub = b % kSub;
    const std::uint64_t width = std::uint64_t{1} << (e - kSubBits);
    return (std::uint64_t{1} << e) + (sub + 1) * width - 1;
  }

  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
};

}  // namespace fuzzyrl::policy
