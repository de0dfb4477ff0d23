// Validation: every rejection names the field path and the offending value.
#include "rt_controller/policy/validate.hpp"

#include <charconv>
#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_controller/policy/bounded_json.hpp"

namespace fuzzyrl::policy {

ValidationError::ValidationError(std::string path, std::string reason)
    : std::runtime_error(path.empty() ? reason : path + ": " + reason),
      path_(std::move(path)),
      reason_(std::move(reason)) {}

std::string base_path(std::size_t base) { return "rule_bases[" + std::to_string(base) + "]"; }
std::string rule_path(std::size_t base, std::size_t rule) {
  return base_path(base) + ".rules[" + std::to_string(rule) + "]";
}
std::string dim_path(std::size_t base, std::size_t rule, std::size_t dim) {
  return rule_path(base, rule) + ".dims[" + std::to_string(dim) + "]";
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc{} ? std::string(buffer, end) : std::to_string(value);
}

namespace {

// Finite and at most limits.max_magnitude in size, so that every step of the
// evaluation stays finite for any input of at most that size (see Limits).
void require_finite(const std::string& path, double value, const Limits& limits) {
  if (!std::isfinite(value)) throw ValidationError(path, "must be a finite number, got " + format_number(value));
  if (std::abs(value) > limits.max_magnitude) {
    throw ValidationError(path, "magnitude " + format_number(value) + " exceeds " + format_number(limits.max_magnitude) +
                                    ": the policy could not be evaluated finitely");
  }
}

void validate_membership(const Membership& dim, const std::string& path, const PlantSpec& spec,
                         const Limits& limits) {
  if (spec.input_index(dim.input) < 0) {
    throw ValidationError(path + ".input", "unknown input '" + dim.input + "' for plant '" + spec.name + "'");
  }
  require_finite(path + ".center", dim.center, limits);
  require_finite(path + ".sigma", dim.sigma, limits);
  if (!(dim.sigma >= limits.min_sigma)) {
    throw ValidationError(path + ".sigma", "must be > 0 (at least " + format_number(limits.min_sigma) + "), got " +
                                               format_number(dim.sigma));
  }
}

void validate_rule(const Rule& rule, std::size_t b, std::size_t r, const PlantSpec& spec, const Limits& limits) {
  const std::string path = rule_path(b, r);
  require_finite(path + ".output", rule.output, limits);
  if (rule.dims.size() > limits.max_dims_per_rule) {
    throw ValidationError(path + ".dims", std::to_string(rule.dims.size()) + " dimensions exceed the limit of " +
                                              std::to_string(limits.max_dims_per_rule));
  }
  for (std::size_t d = 0; d < rule.dims.size(); ++d) validate_membership(rule.dims[d], dim_path(b, r, d), spec, limits);
}

// Each plant action must have exactly one rule base (any order: compile() sorts them).
void validate_actions(const Policy& policy, const PlantSpec& spec) {
  std::vector<int> seen(spec.actions.size(), -1);
  for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
    const std::string& action = policy.rule_bases[b].action;
    int index = -1;
    for (std::size_t a = 0; a < spec.actions.size(); ++a) {
      if (spec.actions[a].name == action) index = static_cast<int>(a);
    }
    if (index < 0) {
      throw ValidationError(base_path(b) + ".action", "unknown action '" + action + "' for plant '" + spec.name + "'");
    }
    if (seen[static_cast<std::size_t>(index)] >= 0) {
      throw ValidationError(base_path(b) + ".action", "action '" + action + "' already has rule base " +
                                                          std::to_string(seen[static_cast<std::size_t>(index)]));
    }
    seen[static_cast<std::size_t>(index)] = static_cast<int>(b);
  }
  for (std::size_t a = 0; a < spec.actions.size(); ++a) {
    if (seen[a] < 0) {
      throw ValidationError("rule_bases", "no rule base for action '" + spec.actions[a].name + "' of plant '" +
                                              spec.name + "'");
    }
  }
}

void validate_provenance(const std::string& provenance, const Limits& limits) {
  if (provenance.size() > limits.max_provenance_bytes) {
    throw ValidationError("provenance", std::to_string(provenance.size()) + " bytes exceed the limit of " +
                                            std::to_string(limits.max_provenance_bytes));
  }
  if (provenance.empty()) return;
  nlohmann::json parsed;
  try {
    parsed = parse_bounded_json(provenance);
  } catch (const JsonTooDeep& e) {
    throw ValidationError("provenance", e.what());
  } catch (const nlohmann::json::exception&) {
    throw ValidationError("provenance", "must be a JSON object");
  }
  if (!parsed.is_object()) throw ValidationError("provenance", "must be a JSON object");
}

}  // namespace

void validate(const Policy& policy, const PlantSpec& spec, const Limits& limits) {
  if (policy.plant != spec.name) {
    throw ValidationError("plant", "policy is for plant '" + policy.plant + "', expected '" + spec.name + "'");
  }
  if (policy.kind == PolicyKind::kUniformRandom) {
    if (!policy.rule_bases.empty()) {
      throw ValidationError("rule_bases", "a uniform_random policy has no rule bases (it draws its actions), got " +
                                              std::to_string(policy.rule_bases.size()));
    }
    validate_provenance(policy.provenance_json, limits);
    return;
  }
  if (policy.rule_bases.size() > limits.max_rule_bases) {
    throw ValidationError("rule_bases", std::to_string(policy.rule_bases.size()) +
                                            " rule bases exceed the limit of " + std::to_string(limits.max_rule_bases));
  }
  for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
    const RuleBase& base = policy.rule_bases[b];
    require_finite(base_path(b) + ".alpha", base.alpha, limits);
    // An empty rule base has no output at all (0/0): reject rather than invent one.
    if (base.rules.empty()) throw ValidationError(base_path(b) + ".rules", "a rule base needs at least one rule");
    if (base.rules.size() > limits.max_rules_per_base) {
      throw ValidationError(base_path(b) + ".rules", std::to_string(base.rules.size()) +
                                                         " rules exceed the limit of " +
                                                         std::to_string(limits.max_rules_per_base));
    }
    for (std::size_t r = 0; r < base.rules.size(); ++r) validate_rule(base.rules[r], b, r, spec, limits);
  }
  validate_actions(policy, spec);
  validate_provenance(policy.provenance_json, limits);
}

std::optional<std::string> validation_error(const Policy& policy, const PlantSpec& spec, const Limits& limits) {
  try {
    validate(policy, spec, limits);
  } catch (const ValidationError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace fuzzyrl::policy
