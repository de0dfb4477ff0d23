// FLL and FCL export.
#include "rt_controller/policy/export.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

std::string num(double value) { return format_number(value); }

// Term names are unique per variable: base, rule and dimension index. (Built by append:
// GCC 12 warns falsely, -Wrestrict, on "b" + std::to_string(b).)
std::string term_name(std::size_t b, std::size_t r, std::size_t d) {
  std::string name = "b";
  name.append(std::to_string(b)).append("_r").append(std::to_string(r)).append("_d").append(std::to_string(d));
  return name;
}
std::string output_term_name(std::size_t r) {
  std::string name = "o";
  name += std::to_string(r);
  return name;
}
// A term with membership 1 everywhere, for rules without dimensions.
constexpr const char* kAlwaysTerm = "always";

bool has_empty_rule(const Policy& policy) {
  for (const RuleBase& base : policy.rule_bases) {
    for (const Rule& rule : base.rules) {
      if (rule.dims.empty()) return true;
    }
  }
  return false;
}

// Output ranges cover the rule outputs (a weighted average never leaves them).
std::pair<double, double> output_range(const RuleBase& base) {
  double low = base.rules.front().output;
  double high = low;
  for (const Rule& rule : base.rules) {
    low = std::min(low, rule.output);
    high = std::max(high, rule.output);
  }
  if (low == high) {
    low -= 1.0;
    high += 1.0;
  }
  return {low, high};
}

const ActionSpec& action_of(const PlantSpec& spec, const std::string& name) {
  for (const ActionSpec& action : spec.actions) {
    if (action.name == name) return action;
  }
  throw ValidationError("action", "unknown action '" + name + "'");
}

// " with W" / " WITH W" when a common rule weight is asked for.
std::string weight_clause(const ExportOptions& options, const char* keyword) {
  if (options.rule_weight == 1.0) return "";
  return std::string(" ") + keyword + " " + num(options.rule_weight);
}

std::string weight_comment(const ExportOptions& options, const char* prefix) {
  if (options.rule_weight == 1.0) return "";
  return std::string(prefix) + "Every rule has weight " + num(options.rule_weight) +
         ": it cancels in the weighted average and keeps fuzzylite\n" + prefix +
         "from dropping rules whose activation is below its tolerance of 1e-6.\n";
}

std::string action_comment(const RuleBase& base, const ActionSpec& action) {
  return "action " + base.action + " = " + num((action.high + action.low) / 2.0) + " + " +
         num((action.high - action.low) / 2.0) + " * tanh(" + num(base.alpha) + " * output " +
         fl_identifier(base.action) + ")";
}

const ExportedInput& exported(const std::vector<ExportedInput>& inputs, const PlantSpec& spec,
                              const std::string& name) {
  const int index = spec.input_index(name);
  for (const ExportedInput& input : inputs) {
    if (input.spec_index == index) return input;
  }
  throw ValidationError("input", "input '" + name + "' is not exported");
}

// The antecedent of rule r of base b in either language's keywords.
std::string antecedent(const Rule& rule, std::size_t b, std::size_t r, const std::vector<ExportedInput>& inputs,
                       const PlantSpec& spec, const char* if_kw, const char* is_kw, const char* and_kw) {
  if (rule.dims.empty()) return std::string(if_kw) + " " + inputs.front().fl_name + " " + is_kw + " " + kAlwaysTerm;
  std::string text = if_kw;
  for (std::size_t d = 0; d < rule.dims.size(); ++d) {
    if (d > 0) text += std::string(" ") + and_kw;
    text += " " + exported(inputs, spec, rule.dims[d].input).fl_name + " " + is_kw + " " + term_name(b, r, d);
  }
  return text;
}

// Evenly spaced samples of a Gaussian over centre +- k sigma cut to the variable's
// range, plus the range ends when they lie outside that window, so that every point is
// inside the RANGE the variable declares and interpolation never clamps inside it.
std::string gaussian_points(double c, double sigma, const ExportedInput& input, const ExportOptions& options) {
  std::vector<double> xs;
  const int n = std::max(options.fcl_points, 3);
  const double lo = std::max(c - options.fcl_sigmas * sigma, input.low);
  const double hi = std::min(c + options.fcl_sigmas * sigma, input.high);
  if (lo >= hi) {
    // The whole window lies outside the range: the tails at the range ends.
    xs = {input.low, input.high};
  } else {
    if (input.low < lo) xs.push_back(input.low);
    for (int i = 0; i < n; ++i) xs.push_back(lo + (hi - lo) * i / (n - 1));
    if (input.high > hi) xs.push_back(input.high);
  }
  std::string text;
  for (double x : xs) {
    const double t = x - c;
    text.append("(").append(num(x)).append(", ");
    text.append(num(std::exp(-t * t / (2.0 * sigma * sigma)))).append(") ");
  }
  return text;
}

}  // namespace

std::string fl_identifier(const std::string& name) {
  std::string id = name;
  std::replace(id.begin(), id.end(), '@', '_');
  return id;
}

std::vector<ExportedInput> exported_inputs(const Policy& policy, const PlantSpec& spec, const ExportOptions& options) {
  std::vector<ExportedInput> inputs;
  auto entry = [&](int index) -> ExportedInput& {
    for (ExportedInput& input : inputs) {
      if (input.spec_index == index) return input;
    }
    const std::string& name = spec.inputs[static_cast<std::size_t>(index)];
    inputs.push_back(ExportedInput{index, name, fl_identifier(name), std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity()});
    return inputs.back();
  };
  for (const RuleBase& base : policy.rule_bases) {
    for (const Rule& rule : base.rules) {
      for (const Membership& m : rule.dims) {
        ExportedInput& input = entry(spec.input_index(m.input));
        input.low = std::min(input.low, m.center - options.range_sigmas * m.sigma);
        input.high = std::max(input.high, m.center + options.range_sigmas * m.sigma);
      }
    }
  }
  // Never wider than the plant's physical range (theta within +-pi, not +-27.8 rad).
  if (!spec.value_ranges.empty()) {
    for (ExportedInput& input : inputs) {
      const auto& r = spec.input_range(input.spec_index);
      input.low = std::max(input.low, r.low);
      input.high = std::min(input.high, r.high);
      if (!(input.low < input.high)) {  // every term lies outside the range
        input.low = r.low;
        input.high = r.high;
      }
    }
  }
  // A policy of constant rules only still needs one input to hang "always" on.
  if (inputs.empty() && !spec.inputs.empty()) {
    ExportedInput& input = entry(0);
    input.low = -1.0;
    input.high = 1.0;
  }
  std::sort(inputs.begin(), inputs.end(), [](const auto& a, const auto& b) { return a.spec_index < b.spec_index; });
  return inputs;
}

static void refuse_uniform_random(const Policy& policy) {
  if (policy.kind == PolicyKind::kUniformRandom) {
    throw ValidationError("kind", "a uniform_random policy has no fuzzy rules to export");
  }
}

std::string export_fll(const Policy& policy, const PlantSpec& spec, const ExportOptions& options) {
  validate(policy, spec);
  refuse_uniform_random(policy);
  const std::vector<ExportedInput> inputs = exported_inputs(policy, spec, options);
  std::string out = "# fuzzyrl policy for plant " + policy.plant + ", version " + std::to_string(policy.version) +
                    ", exported as fuzzylite FLL.\n"
                    "# Each output is the weighted average of rule outputs before tanh; the action is\n";
  for (const RuleBase& base : policy.rule_bases) out += "#   " + action_comment(base, action_of(spec, base.action)) + "\n";
  out += "# Input names: '@' of lagged inputs written as '_' (v@3 -> v_3).\n" + weight_comment(options, "# ");
  out += "Engine: fuzzyrl_" + fl_identifier(policy.plant) + "\n";

  for (const ExportedInput& input : inputs) {
    out += "InputVariable: " + input.fl_name + "\n  enabled: true\n  range: " + num(input.low) + " " +
           num(input.high) + "\n  lock-range: false\n";
    if (&input == &inputs.front() && has_empty_rule(policy)) out += "  term: " + std::string(kAlwaysTerm) + " Constant 1\n";
    for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
      const auto& rules = policy.rule_bases[b].rules;
      for (std::size_t r = 0; r < rules.size(); ++r) {
        for (std::size_t d = 0; d < rules[r].dims.size(); ++d) {
          const Membership& m = rules[r].dims[d];
          if (spec.input_index(m.input) != input.spec_index) continue;
          out += "  term: " + term_name(b, r, d) + " Gaussian " + num(m.center) + " " + num(m.sigma) + "\n";
        }
      }
    }
  }
  for (const RuleBase& base : policy.rule_bases) {
    const auto [low, high] = output_range(base);
    out += "OutputVariable: " + fl_identifier(base.action) + "\n  enabled: true\n  range: " + num(low) + " " +
           num(high) +
           "\n  lock-range: false\n  aggregation: none\n  defuzzifier: WeightedAverage TakagiSugeno\n"
           "  default: nan\n  lock-previous: false\n";
    for (std::size_t r = 0; r < base.rules.size(); ++r) {
      out += "  term: " + output_term_name(r) + " Constant " + num(base.rules[r].output) + "\n";
    }
  }
  for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
    const RuleBase& base = policy.rule_bases[b];
    out += "RuleBlock: " + fl_identifier(base.action) +
           "_rules\n  enabled: true\n  conjunction: AlgebraicProduct\n  disjunction: none\n"
           "  implication: AlgebraicProduct\n  activation: General\n";
    for (std::size_t r = 0; r < base.rules.size(); ++r) {
      out += "  rule: " + antecedent(base.rules[r], b, r, inputs, spec, "if", "is", "and") + " then " +
             fl_identifier(base.action) + " is " + output_term_name(r) + weight_clause(options, "with") + "\n";
    }
  }
  return out;
}

std::string export_fcl(const Policy& policy, const PlantSpec& spec, const ExportOptions& options) {
  validate(policy, spec);
  refuse_uniform_random(policy);
  const std::vector<ExportedInput> inputs = exported_inputs(policy, spec, options);
  // Comments as "//": fuzzylite's FCL importer (the conformance reference) rejects the
  // standard's (* *) comments; jFuzzyLogic and fuzzylite both read "//".
  std::string out = "// fuzzyrl policy for plant " + policy.plant + ", version " + std::to_string(policy.version) +
                    ", exported as IEC 61131-7 FCL.\n"
                    "// FCL has no Gaussian term: each membership exp(-(x - c)^2 / (2 sigma^2)) is sampled into\n"
                    "// a point list of " + std::to_string(options.fcl_points) + " points over c +- " +
                    num(options.fcl_sigmas) +
                    " sigma, cut to the input's RANGE (piecewise linear), so results differ slightly from the\n"
                    "// Gaussians. Each RANGE covers every centre +- " + num(options.range_sigmas) +
                    " sigma, within the plant's physical range.\n"
                    "// Outputs are singletons with COGS, i.e. the weighted average before tanh; the action is\n";
  for (const RuleBase& base : policy.rule_bases) {
    out += "//   " + action_comment(base, action_of(spec, base.action)) + "\n";
  }
  out += "// Input names: '@' of lagged inputs written as '_' (v@3 -> v_3).\n" + weight_comment(options, "// ") + "\n";
  out += "FUNCTION_BLOCK fuzzyrl_" + fl_identifier(policy.plant) + "\n\nVAR_INPUT\n";
  for (const ExportedInput& input : inputs) out += "  " + input.fl_name + " : REAL;\n";
  out += "END_VAR\n\nVAR_OUTPUT\n";
  for (const RuleBase& base : policy.rule_bases) out += "  " + fl_identifier(base.action) + " : REAL;\n";
  out += "END_VAR\n\n";

  for (const ExportedInput& input : inputs) {
    out += "FUZZIFY " + input.fl_name + "\n  RANGE := (" + num(input.low) + " .. " + num(input.high) + ");\n";
    if (&input == &inputs.front() && has_empty_rule(policy)) {
      out += "  TERM " + std::string(kAlwaysTerm) + " := (" + num(input.low) + ", 1) (" + num(input.high) + ", 1);\n";
    }
    for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
      const auto& rules = policy.rule_bases[b].rules;
      for (std::size_t r = 0; r < rules.size(); ++r) {
        for (std::size_t d = 0; d < rules[r].dims.size(); ++d) {
          const Membership& m = rules[r].dims[d];
          if (spec.input_index(m.input) != input.spec_index) continue;
          out += "  TERM " + term_name(b, r, d) + " := " + gaussian_points(m.center, m.sigma, input, options) + ";\n";
        }
      }
    }
    out += "END_FUZZIFY\n\n";
  }
  for (const RuleBase& base : policy.rule_bases) {
    const auto [low, high] = output_range(base);
    out += "DEFUZZIFY " + fl_identifier(base.action) + "\n  RANGE := (" + num(low) + " .. " + num(high) + ");\n";
    for (std::size_t r = 0; r < base.rules.size(); ++r) {
      out += "  TERM " + output_term_name(r) + " := " + num(base.rules[r].output) + ";\n";
    }
    out += "  METHOD : COGS;\n  DEFAULT := 0;\nEND_DEFUZZIFY\n\n";
  }
  // Rule keywords in lower case: IEC 61131 keywords are case-insensitive, and fuzzylite's
  // rule parser (the conformance reference) silently drops rules written "IF ... IS".
  for (std::size_t b = 0; b < policy.rule_bases.size(); ++b) {
    const RuleBase& base = policy.rule_bases[b];
    out += "RULEBLOCK " + fl_identifier(base.action) + "_rules\n  AND : PROD;\n  ACT : PROD;\n";
    for (std::size_t r = 0; r < base.rules.size(); ++r) {
      out += "  RULE " + std::to_string(r + 1) + " : " +
             antecedent(base.rules[r], b, r, inputs, spec, "if", "is", "and") + " then " + fl_identifier(base.action) +
             " is " + output_term_name(r) + weight_clause(options, "with") + ";\n";
    }
    out += "END_RULEBLOCK\n\n";
  }
  out += "END_FUNCTION_BLOCK\n";
  return out;
}

}  // namespace fuzzyrl::policy
