#pragma once
// Shared helpers of the IB tests: where the golden files are and what they are.
#include <ostream>
#include <string>
#include <vector>

namespace fuzzyrl::plants::test {

inline std::string golden_path(const std::string& file) { return std::string(FUZZYRL_IB_GOLDEN_DIR) + "/" + file; }

struct GoldenCase {
  const char* file;
  double setpoint;
  bool stationary;
  unsigned env_seed;
};

// gtest prints parameters with this (instead of their bytes).
inline void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.file; }

inline const std::vector<GoldenCase>& golden_cases() {
  static const std::vector<GoldenCase> cases = {
      {"ib_p010_random.csv", 10, true, 1010},   {"ib_p010_zero.csv", 10, true, 2010},
      {"ib_p010_edge.csv", 10, true, 3010},     {"ib_p050_random.csv", 50, true, 1050},
      {"ib_p050_zero.csv", 50, true, 2050},     {"ib_p050_edge.csv", 50, true, 3050},
      {"ib_p100_random.csv", 100, true, 1100},  {"ib_p100_zero.csv", 100, true, 2100},
      {"ib_p100_edge.csv", 100, true, 3100},    {"ib_p050_nonstationary_random.csv", 50, false, 4050},
      {"ib_p100_nonstationary_random.csv", 100, false, 4100}};
  return cases;
}

}  // namespace fuzzyrl::plants::test
