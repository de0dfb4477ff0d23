#pragma once
// Small statistics helpers for harness reports (not real-time code).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace fuzzyrl::hil {

// Percentiles p50/p99/p99.9/max of a sample (nearest rank); all NaN when empty.
struct Percentiles {
  double p50 = NAN;
  double p99 = NAN;
  double p999 = NAN;
  double max = NAN;
  std::size_t count = 0;
};

// Sorts a copy of `values`.
inline Percentiles percentiles(std::vector<double> values) {
  Percentiles p;
  p.count = values.size();
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) ;
    return values[std::min(values.size() - 1, i == 0 ? 0 : i - 1)];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.p999 = rank(0.999);
  p.max = values.back();
  return p;
}

}  // namespace fuzzyrl::hil
