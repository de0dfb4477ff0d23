// FPSRL's flat parameter vector; the layout and bounds are described in encoding.hpp.
#include "trainer/fpsrl/encoding.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include "plants/registry.hpp"

namespace fuzzyrl::trainer {
namespace {

std::string num(double v) { return std::to_string(v); }

void check_options(const EncodingOptions& o) {
  const auto ordered = [](double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && lo < hi; };
  if (!(o.sigma_min_fraction > 0.0) || !ordered(o.sigma_min_fraction, o.sigma_max_fraction)) {
    throw std::invalid_argument("encoding: need 0 < sigma_min_fraction < sigma_max_fraction, got " +
                                num(o.sigma_min_fraction) + " and " + num(o.sigma_max_fraction));
  }
  if (!ordered(o.output_low, o.output_high)) {
    throw std::invalid_argument("encoding: output range [" + num(o.output_low) + ", " + num(o.output_high) +
                                "] is not a finite interval");
  }
  if (!ordered(o.alpha_low, o.alpha_high)) {
    throw std::invalid_argument("encoding: alpha range [" + num(o.alpha_low) + ", " + num(o.alpha_high) +
                                "] is not a finite interval");
  }
}

// The layout must name the spec's actions in order, known inputs, no repeats.
void check_layout(const policy::PlantSpec& spec, const PolicyLayout& layout) {
  if (layout.plant != spec.name) {
    throw std::invalid_argument("layout.plant '" + layout.plant + "' does not match the plant '" + spec.name + "'");
  }
  if (layout.bases.size() != spec.actions.size()) {
    throw std::invalid_argument("layout has " + std::to_string(layout.bases.size()) + " rule bases; plant '" +
                                spec.name + "' has " + std::to_string(spec.actions.size()) + " actions");
  }
  for (std::size_t b = 0; b < layout.bases.size(); ++b) {
    const RuleBaseLayout& base = layout.bases[b];
    const std::string where = "layout.bases[" + std::to_string(b) + "]";
    if (base.action != spec.actions[b].name) {
      throw std::invalid_argument(where + ".action is '" + base.action + "'; expected '" + spec.actions[b].name + "'");
    }
    if (base.rules == 0) throw std::invalid_argument(where + ".rules must be at least 1");
    std::set<int> seen;
    for (const std::string& input : base.inputs) {
      const int index = spec.input_index(input);
      if (index < 0) throw std::invalid_argument(where + ": unknown input '" + input + "' for plant '" + spec.name + "'");
      if (!seen.insert(index).second) throw std::invalid_argument(where + ": input '" + input + "' appears twice");
    }
  }
}

ValueRange widened(ValueRange r, const std::string& input) {
  if (!std::isfinite(r.low) || !std::isfinite(r.high) || r.low > r.high) {
    throw std::invalid_argument("encoding: observed range of input '" + input + "' is [" + num(r.low) + ", " +
                                num(r.high) + "]; need finite low <= high");
  }
  if (r.high - r.low <= 1e-12 * (1.0 + std::abs(r.low))) return ValueRange{r.low - 0.5, r.high + 0.5};
  return r;
}

}  // namespace

PolicyLayout full_layout(const policy::PlantSpec& spec, std::size_t rules, bool mirrored) {
  PolicyLayout layout{spec.name, {}};
  for (const policy::ActionSpec& action : spec.actions) layout.bases.push_back(RuleBaseLayout{action.name, spec.inputs, rules, mirrored});
  return layout;
}

PolicyLayout cartpole_layout(std::size_t rules, bool mirrored) { return full_layout(policy::cartpole_spec(), rules, mirrored); }

PolicyLayout ib_layout(const std::vector<std::vector<std::string>>& features_per_action, std::size_t top_k,
                       std::size_t rules) {
  const policy::PlantSpec& spec = policy::ib_spec();
  if (features_per_action.size() != spec.actions.size()) {
    throw std::invalid_argument("IB layout needs " + std::to_string(spec.actions.size()) +
                                " feature lists (delta_v, delta_g, delta_h), got " +
                                std::to_string(features_per_action.size()));
  }
  PolicyLayout layout{spec.name, {}};
  for (std::size_t a = 0; a < spec.actions.size(); ++a) {
    const auto& list = features_per_action[a];
    if (list.size() < top_k) {
      throw std::invalid_argument("feature list of " + spec.actions[a].name + " has " + std::to_string(list.size()) +
                                  " entries; need " + std::to_string(top_k));
    }
    layout.bases.push_back(
        RuleBaseLayout{spec.actions[a].name, {list.begin(), list.begin() + static_cast<std::ptrdiff_t>(top_k)}, rules});
  }
  return layout;
}

int layout_complexity(const PolicyLayout& layout) {
  // Build the structure with placeholder numbers and let policy::complexity() count,
  // so the two can never disagree.
  policy::Policy p;
  p.plant = layout.plant;
  for (const RuleBaseLayout& base : layout.bases) {
    policy::RuleBase rb;
    rb.action = base.action;
    policy::Rule rule;
    for (const std::string& input : base.inputs) rule.dims.push_back(policy::Membership{input, 0.0, 1.0});
    rb.rules.assign(base.rules, rule);
    p.rule_bases.push_back(std::move(rb));
  }
  return policy::complexity(p);
}

std::string observation_of_input(const std::string& input) {
  const auto at = input.find('@');
  return at == std::string::npos ? input : input.substr(0, at);
}

FlatEncoding::FlatEncoding(const policy::PlantSpec& spec, PolicyLayout layout,
                           const std::vector<ValueRange>& input_ranges, const EncodingOptions& options)
    : layout_(std::move(layout)) {
  check_options(options);
  check_layout(spec, layout_);
  if (input_ranges.size() != spec.inputs.size()) {
    throw std::invalid_argument("encoding: " + std::to_string(input_ranges.size()) + " input ranges given; plant '" +
                                spec.name + "' has " + std::to_string(spec.inputs.size()) + " inputs");
  }
  const auto push = [this](double lo, double hi, std::string name) {
    bounds_.low.push_back(lo);
    bounds_.high.push_back(hi);
    names_.push_back(std::move(name));
  };
  for (const RuleBaseLayout& base : layout_.bases) {
    std::vector<ValueRange> ranges;
    for (const std::string& input : base.inputs) {
      const auto index = static_cast<std::size_t>(spec.input_index(input));
      ranges.push_back(widened(input_ranges[index], input));
    }
    const plants::PlantInfo* plant = plants::find_plant_info(layout_.plant);
    if (base.mirrored && (base.rules % 2 != 0 || plant == nullptr || !plant->mirror_symmetric)) {
      throw std::invalid_argument("encoding: mirrored rules need an even number of rules and a symmetric plant (cartpole); got " +
                                  std::to_string(base.rules) + " rules for '" + layout_.plant + "'");
    }
    const std::size_t free_rules = base.mirrored ? base.rules / 2 : base.rules;
    for (std::size_t r = 0; r < free_rules; ++r) {
      const std::string rule = base.action + ".rule[" + std::to_string(r) + "]";
      for (std::size_t d = 0; d < ranges.size(); ++d) {
        push(ranges[d].low, ranges[d].high, rule + ".center(" + base.inputs[d] + ")");
      }
      for (std::size_t d = 0; d < ranges.size(); ++d) {
        const double width = ranges[d].high - ranges[d].low;
        push(options.sigma_min_fraction * width, options.sigma_max_fraction * width,
             rule + ".sigma(" + base.inputs[d] + ")");
      }
      push(options.output_low, options.output_high, rule + ".output");
    }
    push(options.alpha_low, options.alpha_high, base.action + ".alpha");
  }
}

std::string FlatEncoding::parameter_name(std::size_t k) const {
  if (k >= names_.size()) throw std::out_of_range("parameter index " + std::to_string(k) + " out of range");
  return names_[k];
}

policy::Policy FlatEncoding::decode(std::span<const double> x) const {
  if (x.size() != dimension()) {
    throw std::invalid_argument("decode: parameter vector has " + std::to_string(x.size()) + " entries; layout needs " +
                                std::to_string(dimension()));
  }
  policy::Policy p;
  p.plant = layout_.plant;
  std::size_t k = 0;
  for (const RuleBaseLayout& base : layout_.bases) {
    policy::RuleBase rb;
    rb.action = base.action;
    const std::size_t dims = base.inputs.size();
    const std::size_t free_rules = base.mirrored ? base.rules / 2 : base.rules;
    for (std::size_t r = 0; r < free_rules; ++r) {
      policy::Rule rule;
      for (std::size_t d = 0; d < dims; ++d) {
        rule.dims.push_back(policy::Membership{base.inputs[d], x[k + d], x[k + dims + d]});
      }
      k += 2 * dims;
      rule.output = x[k++];
      rb.rules.push_back(std::move(rule));
    }
    if (base.mirrored) {
      for (std::size_t r = 0; r < free_rules; ++r) {
        policy::Rule mirror = rb.rules[r];
        for (policy::Membership& m : mirror.dims) m.center = -m.center;
        mirror.output = -mirror.output;
        rb.rules.push_back(std::move(mirror));
      }
    }
    rb.alpha = x[k++];
    p.rule_bases.push_back(std::move(rb));
  }
  return p;
}

std::vector<double> FlatEncoding::encode(const policy::Policy& p) const {
  const auto mismatch = [](const std::string& what) { return std::invalid_argument("encode: " + what); };
  if (p.plant != layout_.plant) throw mismatch("policy is for plant '" + p.plant + "', layout for '" + layout_.plant + "'");
  if (p.rule_bases.size() != layout_.bases.size()) {
    throw mismatch("policy has " + std::to_string(p.rule_bases.size()) + " rule bases, layout " +
                   std::to_string(layout_.bases.size()));
  }
  std::vector<double> x;
  x.reserve(dimension());
  for (std::size_t b = 0; b < layout_.bases.size(); ++b) {
    const RuleBaseLayout& base = layout_.bases[b];
    const policy::RuleBase& rb = p.rule_bases[b];
    const std::string where = "rule_bases[" + std::to_string(b) + "]";
    if (rb.action != base.action) throw mismatch(where + ".action is '" + rb.action + "', layout '" + base.action + "'");
    if (rb.rules.size() != base.rules) {
      throw mismatch(where + " has " + std::to_string(rb.rules.size()) + " rules, layout " +
                     std::to_string(base.rules));
    }
    const std::size_t free_rules = base.mirrored ? base.rules / 2 : base.rules;
    for (std::size_t r = 0; r < free_rules; ++r) {
      const policy::Rule& rule = rb.rules[r];
      if (base.mirrored) {
        const policy::Rule& mirror = rb.rules[r + free_rules];
        bool mirrored = mirror.output == -rule.output && mirror.dims.size() == rule.dims.size();
        for (std::size_t d = 0; mirrored && d < rule.dims.size(); ++d) {
          mirrored = mirror.dims[d].input == rule.dims[d].input && mirror.dims[d].center == -rule.dims[d].center &&
                     mirror.dims[d].sigma == rule.dims[d].sigma;
        }
        if (!mirrored) {
          throw mismatch(where + ".rules[" + std::to_string(r + free_rules) + "] is not the mirror of rules[" +
                         std::to_string(r) + "]");
        }
      }
      bool same = rule.dims.size() == base.inputs.size();
      for (std::size_t d = 0; same && d < rule.dims.size(); ++d) same = rule.dims[d].input == base.inputs[d];
      if (!same) throw mismatch(where + ".rules[" + std::to_string(r) + "] does not read the layout's inputs in order");
      for (const auto& m : rule.dims) x.push_back(m.center);
      for (const auto& m : rule.dims) x.push_back(m.sigma);
      x.push_back(rule.output);
    }
    x.push_back(rb.alpha);
  }
  return x;
}

}  // namespace fuzzyrl::trainer
