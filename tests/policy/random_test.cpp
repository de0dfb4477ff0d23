// Seeded random policies: valid, reproducible, shaped as asked.
#include <gtest/gtest.h>

#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

TEST(PolicyRandom, SameSeedSamePolicyOtherSeedOther) {
  EXPECT_EQ(to_json(random_policy(ib_spec(), 5)), to_json(random_policy(ib_spec(), 5)));
  EXPECT_NE(to_json(random_policy(ib_spec(), 5)), to_json(random_policy(ib_spec(), 6)));
}

TEST(PolicyRandom, ShapeAndRangesAsAsked) {
  RandomPolicyOptions options;
  options.rules_per_base = 6;
  options.inputs_per_rule = 3;
  options.sigma_low = 0.5;
  options.sigma_high = 0.6;
  const Policy policy = random_policy(ib_spec(), 11, options);
  EXPECT_EQ(validation_error(policy, ib_spec()), std::nullopt);
  ASSERT_EQ(policy.rule_bases.size(), 3u);
  for (const RuleBase& base : policy.rule_bases) {
    ASSERT_EQ(base.rules.size(), 6u);
    for (const Rule& rule : base.rules) {
      ASSERT_EQ(rule.dims.size(), 3u);
      EXPECT_NE(rule.dims[0].input, rule.dims[1].input);  // drawn without replacement
      EXPECT_NE(rule.dims[1].input, rule.dims[2].input);
      EXPECT_NE(rule.dims[0].input, rule.dims[2].input);
      for (const Membership& m : rule.dims) {
        EXPECT_GE(m.sigma, 0.5);
        EXPECT_LT(m.sigma, 0.6);
      }
    }
  }
}

TEST(PolicyRandom, UsesEveryListedInputWhenAskedForAll) {
  RandomPolicyOptions options;
  options.inputs = {"p", "v@0", "c@3"};
  options.inputs_per_rule = 0;
  const Policy policy = random_policy(ib_spec(), 2, options);
  for (const RuleBase& base : policy.rule_bases) {
    for (const Rule& rule : base.rules) EXPECT_EQ(rule.dims.size(), 3u);
  }
}

TEST(PolicyRandom, RejectsImpossibleOptions) {
  RandomPolicyOptions options;
  options.inputs_per_rule = 5;
  EXPECT_THROW(random_policy(cartpole_spec(), 1, options), std::invalid_argument);
  options.inputs_per_rule = 1;
  options.inputs = {"nope"};
  EXPECT_THROW(random_policy(cartpole_spec(), 1, options), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::policy
