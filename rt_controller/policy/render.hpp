#pragma once
// Reading a policy as a human: one line per rule, as an engineer would say it,
// "IF theta is about 3.05 (±0.41) AND rho is about 0.10 (±1.9) THEN force +0.83".
//
// Thread contract: pure functions; any non-RT thread. Allocate.
#include <string>
#include <vector>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::policy {

// "IF ... THEN <action> <output>"; a rule without dimensions reads "ALWAYS <action> <output>".
std::string rule_text(const Rule& rule, const std::string& action);

// Canonical spec names of the inputs the policy reads, in spec order ("p" shows as "p@0").
std::vector<std::string> used_input_names(const Policy& policy, const PlantSpec& spec);

// The whole policy: plant, version, complexity, inputs used, each rule base with its
// alpha and action range, one line per rule. The policy must be valid.
std::string render_text(const Policy& policy, const PlantSpec& spec);

// The same as one JSON object (fields: plant, version, complexity, inputs_used,
// max_lag, rule_bases[{action, alpha, low, high, rules[{text, output, dims}]}], provenance).
std::string render_json(const Policy& policy, const PlantSpec& spec);

}  // namespace fuzzyrl::policy
