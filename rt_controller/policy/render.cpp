// Human rendering of policies.
#include "rt_controller/policy/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/bounded_json.hpp"

namespace fuzzyrl::policy {
namespace {

// printf formats as a macro argument keep them literal (format-string checks stay on).
#define FUZZYRL_FORMAT(format, value)                      \
  [](double v) {                                           \
    char buffer[64];                                       \
    std::snprintf(buffer, sizeof buffer, format, v);       \
    return std::string(buffer);                            \
  }(value)

// Two decimals read well for values of order 0.01 .. 1000; smaller ones keep three
// significant digits instead of turning into "0.00".
std::string centre_text(double value) {
  return (value == 0.0 || std::fabs(value) >= 0.01) ? FUZZYRL_FORMAT("%.2f", value) : FUZZYRL_FORMAT("%.3g", value);
}
std::string width_text(double sigma) { return FUZZYRL_FORMAT("%.2g", sigma); }
std::string output_text(double value) {
  return (value == 0.0 || std::fabs(value) >= 0.01) ? FUZZYRL_FORMAT("%+.2f", value) : FUZZYRL_FORMAT("%+.3g", value);
}

const ActionSpec* action_spec(const PlantSpec& spec, const std::string& name) {
  for (const ActionSpec& action : spec.actions) {
    if (action.name == name) return &action;
  }
  return nullptr;
}

}  // namespace

std::string rule_text(const Rule& rule, const std::string& action) {
  std::string text = rule.dims.empty() ? "ALWAYS" : "IF";
  for (std::size_t d = 0; d < rule.dims.size(); ++d) {
    const Membership& m = rule.dims[d];
    text += (d == 0 ? " " : " AND ") + m.input + " is about " + centre_text(m.center) + " (\u00b1" +
            width_text(m.sigma) + ")";
  }
  text += (rule.dims.empty() ? " " : " THEN ") + action + " " + output_text(rule.output);
  return text;
}

std::vector<std::string> used_input_names(const Policy& policy, const PlantSpec& spec) {
  std::vector<int> indices;
  for (const RuleBase& base : policy.rule_bases) {
    for (const Rule& rule : base.rules) {
      for (const Membership& m : rule.dims) indices.push_back(spec.input_index(m.input));
    }
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  std::vector<std::string> names;
  for (int index : indices) {
    if (index >= 0) names.push_back(spec.inputs[static_cast<std::size_t>(index)]);
  }
  return names;
}

std::string render_text(const Policy& policy, const PlantSpec& spec) {
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, spec);
  std::string text = "policy for " + policy.plant + ", version " + std::to_string(policy.version) + "\n";
  text += "complexity: " + std::to_string(compiled.complexity()) + "\n";
  std::string inputs;
  for (const std::string& name : used_input_names(policy, spec)) inputs += (inputs.empty() ? "" : ", ") + name;
  text += "inputs used: " + (inputs.empty() ? std::string("(none)") : inputs) + "\n";
  if (compiled.max_lag() > 0) text += "deepest lag: " + std::to_string(compiled.max_lag()) + "\n";
  if (policy.kind == PolicyKind::kUniformRandom) {
    text += "\nuniformly random actions (no rules), seed " + std::to_string(policy.random_seed) + ":\n";
    for (const ActionSpec& action : spec.actions) {
      text += "  " + action.name + " uniform in [" + FUZZYRL_FORMAT("%g", action.low) + ", " +
              FUZZYRL_FORMAT("%g", action.high) + ")\n";
    }
    return text;
  }
  for (const RuleBase& base : policy.rule_bases) {
    const ActionSpec* action = action_spec(spec, base.action);
    text += "\n" + base.action + " = " + FUZZYRL_FORMAT("%g", (action->high - action->low) / 2.0) +
            " * tanh(" + FUZZYRL_FORMAT("%.3g", base.alpha) + " * weighted average of rule outputs)";
    const double offset = (action->high + action->low) / 2.0;
    if (offset != 0.0) text += " + " + FUZZYRL_FORMAT("%g", offset);
    text += ", range [" + FUZZYRL_FORMAT("%g", action->low) + ", " + FUZZYRL_FORMAT("%g", action->high) + "]\n";
    for (std::size_t r = 0; r < base.rules.size(); ++r) {
      text += "  rule " + std::to_string(r + 1) + ": " + rule_text(base.rules[r], base.action) + "\n";
    }
  }
  return text;
}

std::string render_json(const Policy& policy, const PlantSpec& spec) {
  using ojson = nlohmann::ordered_json;
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, spec);
  ojson bases = ojson::array();
  for (const RuleBase& base : policy.rule_bases) {
    const ActionSpec* action = action_spec(spec, base.action);
    ojson rules = ojson::array();
    for (const Rule& rule : base.rules) {
      ojson dims = ojson::array();
      for (const Membership& m : rule.dims) {
        dims.push_back(ojson{{"input", m.input}, {"center", m.center}, {"sigma", m.sigma}});
      }
      rules.push_back(ojson{{"text", rule_text(rule, base.action)}, {"output", rule.output}, {"dims", dims}});
    }
    bases.push_back(ojson{{"action", base.action}, {"alpha", base.alpha}, {"low", action->low},
                          {"high", action->high}, {"rules", rules}});
  }
  ojson doc{{"plant", policy.plant},
            {"version", policy.version},
            {"kind", kind_name(policy.kind)},
            {"complexity", compiled.complexity()},
            {"inputs_used", used_input_names(policy, spec)},
            {"max_lag", compiled.max_lag()},
            {"rule_bases", bases},
            {"provenance", policy.provenance_json.empty() ? ojson::object() : parse_bounded_json<ojson>(policy.provenance_json)}};
  return doc.dump();
}

}  // namespace fuzzyrl::policy
