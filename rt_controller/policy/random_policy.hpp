#pragma once
// Seeded random policies, for tests, benchmarks and as starting points of searches in
// other areas. The same spec, seed and options give the same policy on every machine
// (own uniform mapping of a std::mt19937_64 stream, no std:: distributions).
//
// Thread contract: pure function; any thread. Allocates; throws std::invalid_argument
// for impossible options (naming the option).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::policy {

struct RandomPolicyOptions {
  std::size_t rules_per_base = 2;
  // Inputs of each rule, drawn without replacement from `inputs`; 0 = all of them.
  std::size_t inputs_per_rule = 4;
  // Candidate input names; empty = every input of the plant spec.
  std::vector<std::string> inputs;
  double center_low = -1.0, center_high = 1.0;
  double sigma_low = 0.2, sigma_high = 2.0;
  double output_low = -1.0, output_high = 1.0;
  double alpha_low = 0.5, alpha_high = 3.0;
  std::uint64_t version = 1;
};

// One rule base per action of `spec`; the result passes validate().
Policy random_policy(const PlantSpec& spec, std::uint64_t seed, const RandomPolicyOptions& options = {});

}  // namespace fuzzyrl::policy
