// Seeded random policies with a platform-independent mapping of the random stream.
#include "rt_controller/policy/random_policy.hpp"

#include <random>
#include <stdexcept>

namespace fuzzyrl::policy {
namespace {

// Uniform in [low, high) from the top 53 bits: the same on every standard library.
double uniform(std::mt19937_64& rng, double low, double high) {
  const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return low + (high - low) * unit;
}

// Uniform index in [0, n) by rejection, again independent of the standard library.
std::size_t uniform_index(std::mt19937_64& rng, std::size_t n) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t x = rng();
  while (x >= limit) x = rng();
  return static_cast<std::size_t>(x % n);
}

std::vector<std::string> candidates(const PlantSpec& spec, const RandomPolicyOptions& options) {
  if (options.inputs.empty()) return spec.inputs;
  for (const std::string& input : options.inputs) {
    if (spec.input_index(input) < 0) {
      throw std::invalid_argument("random_policy: inputs: unknown input '" + input + "' for plant '" + spec.name + "'");
    }
  }
  return options.inputs;
}

}  // namespace

Policy random_policy(const PlantSpec& spec, std::uint64_t seed, const RandomPolicyOptions& options) {
  const std::vector<std::string> pool = candidates(spec, options);
  const std::size_t per_rule = options.inputs_per_rule == 0 ? pool.size() : options.inputs_per_rule;
  if (per_rule > pool.size()) {
    throw std::invalid_argument("random_policy: inputs_per_rule " + std::to_string(per_rule) + " exceeds the " +
                                std::to_string(pool.size()) + " candidate inputs");
  }
  if (options.rules_per_base == 0) throw std::invalid_argument("random_policy: rules_per_base must be at least 1");
  if (!(options.sigma_low > 0.0)) throw std::invalid_argument("random_policy: sigma_low must be > 0");

  std::mt19937_64 rng(seed);
  Policy policy;
  policy.plant = spec.name;
  policy.version = options.version;
  policy.provenance_json = "{\"method\":\"random_policy\",\"seed\":" + std::to_string(seed) + "}";
  for (const ActionSpec& action : spec.actions) {
    RuleBase base;
    base.action = action.name;
    base.alpha = uniform(rng, options.alpha_low, options.alpha_high);
    for (std::size_t r = 0; r < options.rules_per_base; ++r) {
      Rule rule;
      rule.output = uniform(rng, options.output_low, options.output_high);
      // Partial Fisher-Yates shuffle: the first per_rule entries are the rule's inputs.
      std::vector<std::string> order = pool;
      for (std::size_t d = 0; d < per_rule; ++d) {
        std::swap(order[d], order[d + uniform_index(rng, order.size() - d)]);
        Membership m;
        m.input = order[d];
        m.center = uniform(rng, options.center_low, options.center_high);
        m.sigma = uniform(rng, options.sigma_low, options.sigma_high);
        rule.dims.push_back(std::move(m));
      }
      base.rules.push_back(std::move(rule));
    }
    policy.rule_bases.push_back(std::move(base));
  }
  return policy;
}

}  // namespace fuzzyrl::policy
