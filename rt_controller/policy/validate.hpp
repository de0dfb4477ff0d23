#pragma once
// Validation of a Policy against its plant before anything runs it: finite numbers of
// bounded magnitude, sigma > 0, known input and action names, one rule base per plant action, and size
// limits so that a hostile file or DDS sample cannot exhaust memory.
//
// Thread contract: pure functions of their arguments; any thread may call them. They
// allocate (messages, name lookups), so they are not real-time safe: the controller
// calls validation_error() on its non-RT policy thread before compiling.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::policy {

// Size limits. Defaults allow every structure of the paper with wide margins (the IB
// window has 180 inputs) while bounding a policy to a few MB.
struct Limits {
  std::size_t max_rule_bases = 4;
  std::size_t max_rules_per_base = 64;
  std::size_t max_dims_per_rule = 180;
  std::size_t max_file_bytes = 8u << 20;       // policy files and JSON text
  std::size_t max_provenance_bytes = 1u << 20;  // serialised provenance object
  // Smallest sigma: below it 1 / (2 sigma^2) loses meaning (a crisp set at best).
  double min_sigma = 1e-9;
  // Largest magnitude of a centre, sigma, rule output or alpha. With it and min_sigma,
  // every exponent sum ((x - c)^2 / (2 sigma^2) over up to max_dims_per_rule
  // dimensions), weighted average and tanh argument is finite for every input of at
  // most this magnitude (far beyond any plant's range), so a valid policy never
  // computes NaN: a centre and sigma of 1e308 gave inf * 0.
  double max_magnitude = 1e100;
};

// A rejected policy: path() names the field (e.g. "rule_bases[0].rules[2].dims[1].sigma",
// empty for the whole document), reason() says what is wrong with the offending value;
// what() is "path: reason".
class ValidationError : public std::runtime_error {
 public:
  ValidationError(std::string path, std::string reason);
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_;
  std::string reason_;
};

// Throws ValidationError for the first problem found.
void validate(const Policy& policy, const PlantSpec& spec, const Limits& limits = {});

// The same without throwing: the first problem as "path: reason", or nullopt if valid.
std::optional<std::string> validation_error(const Policy& policy, const PlantSpec& spec,
                                            const Limits& limits = {});

// Field paths as used in messages, e.g. dim_path(0, 2, 1) = "rule_bases[0].rules[2].dims[1]".
std::string base_path(std::size_t base);
std::string rule_path(std::size_t base, std::size_t rule);
std::string dim_path(std::size_t base, std::size_t rule, std::size_t dim);

// A double as a message shows it: shortest round-trip form ("nan", "inf" included).
std::string format_number(double value);

}  // namespace fuzzyrl::policy
