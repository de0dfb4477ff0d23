// Validation: each rejection names the field path and the reason (table-driven).
#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "tests/policy/test_names.hpp"

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Policy valid_cartpole() {
  Policy policy;
  policy.plant = "cartpole";
  Rule a{{{"theta", 3.05, 0.41}, {"rho", 0.10, 1.9}}, 0.83};
  Rule b{{{"theta_dot", 0.0, 1.0}}, -0.5};
  Rule c{{{"rho_dot", 0.0, 1.0}}, 0.1};
  policy.rule_bases = {RuleBase{"force", 1.5, {a, b, c}}};
  return policy;
}

Policy valid_ib() {
  Policy policy;
  policy.plant = "ib";
  for (const char* action : {"delta_v", "delta_g", "delta_h"}) {
    policy.rule_bases.push_back(RuleBase{action, 1.0, {Rule{{{"p", 50.0, 10.0}, {"c@13", 100.0, 30.0}}, 0.3}}});
  }
  return policy;
}

struct Case {
  const char* name;
  std::function<void(Policy&)> mutate;
  const char* path;    // expected ValidationError::path()
  const char* reason;  // expected substring of the reason
};

class PolicyValidateTable : public ::testing::TestWithParam<Case> {};

TEST_P(PolicyValidateTable, RejectsWithPathAndReason) {
  const Case& c = GetParam();
  Policy policy = valid_cartpole();
  c.mutate(policy);
  try {
    validate(policy, cartpole_spec());
    FAIL() << "accepted: " << c.name;
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.path(), c.path) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()), std::string(c.path) + ": " + e.reason());
  }
  // The non-throwing form reports the same message.
  const auto message = validation_error(policy, cartpole_spec());
  ASSERT_TRUE(message.has_value());
  EXPECT_EQ(message->rfind(c.path, 0), 0u) << *message;
}

auto dim = [](Policy& p) -> Membership& { return p.rule_bases[0].rules[0].dims[1]; };

INSTANTIATE_TEST_SUITE_P(
    Cases, PolicyValidateTable,
    ::testing::Values(
        Case{"wrong plant", [](Policy& p) { p.plant = "ib"; }, "plant", "expected 'cartpole'"},
        Case{"nan sigma", [](Policy& p) { dim(p).sigma = kNan; }, "rule_bases[0].rules[0].dims[1].sigma", "finite"},
        Case{"inf sigma", [](Policy& p) { dim(p).sigma = kInf; }, "rule_bases[0].rules[0].dims[1].sigma", "inf"},
        Case{"negative sigma", [](Policy& p) { dim(p).sigma = -1.9; }, "rule_bases[0].rules[0].dims[1].sigma",
             "must be > 0"},
        Case{"zero sigma", [](Policy& p) { dim(p).sigma = 0.0; }, "rule_bases[0].rules[0].dims[1].sigma", "got 0"},
        Case{"tiny sigma", [](Policy& p) { dim(p).sigma = 1e-200; }, "rule_bases[0].rules[0].dims[1].sigma",
             "at least"},
        Case{"nan center", [](Policy& p) { dim(p).center = kNan; }, "rule_bases[0].rules[0].dims[1].center",
             "got nan"},
        Case{"-inf center", [](Policy& p) { dim(p).center = -kInf; }, "rule_bases[0].rules[0].dims[1].center",
             "got -inf"},
        // A centre and sigma of 1e308 validated and then computed NaN (inf * 0).
        Case{"huge center", [](Policy& p) { dim(p).center = 1e308; }, "rule_bases[0].rules[0].dims[1].center",
             "could not be evaluated finitely"},
        Case{"huge sigma", [](Policy& p) { dim(p).sigma = 1e308; }, "rule_bases[0].rules[0].dims[1].sigma",
             "exceeds 1e+100"},
        Case{"huge output", [](Policy& p) { p.rule_bases[0].rules[2].output = -1e200; }, "rule_bases[0].rules[2].output",
             "could not be evaluated finitely"},
        Case{"huge alpha", [](Policy& p) { p.rule_bases[0].alpha = 1e101; }, "rule_bases[0].alpha",
             "could not be evaluated finitely"},
        Case{"unknown input", [](Policy& p) { dim(p).input = "v@0"; }, "rule_bases[0].rules[0].dims[1].input",
             "unknown input 'v@0'"},
        Case{"nan output", [](Policy& p) { p.rule_bases[0].rules[2].output = kNan; }, "rule_bases[0].rules[2].output",
             "finite"},
        Case{"inf alpha", [](Policy& p) { p.rule_bases[0].alpha = kInf; }, "rule_bases[0].alpha", "finite"},
        Case{"empty rule base", [](Policy& p) { p.rule_bases[0].rules.clear(); }, "rule_bases[0].rules",
             "at least one rule"},
        Case{"too many rules", [](Policy& p) { p.rule_bases[0].rules.resize(65); }, "rule_bases[0].rules",
             "65 rules exceed the limit of 64"},
        Case{"too many dims",
             [](Policy& p) { p.rule_bases[0].rules[1].dims.resize(181, Membership{"rho", 0.0, 1.0}); },
             "rule_bases[0].rules[1].dims", "181 dimensions exceed"},
        Case{"no rule bases", [](Policy& p) { p.rule_bases.clear(); }, "rule_bases", "no rule base for action 'force'"},
        Case{"unknown action", [](Policy& p) { p.rule_bases[0].action = "torque"; }, "rule_bases[0].action",
             "unknown action 'torque'"},
        Case{"duplicate action", [](Policy& p) { p.rule_bases.push_back(p.rule_bases[0]); }, "rule_bases[1].action",
             "already has rule base 0"},
        Case{"too many rule bases", [](Policy& p) { p.rule_bases.resize(5, p.rule_bases[0]); }, "rule_bases",
             "5 rule bases exceed the limit of 4"},
        Case{"provenance not an object", [](Policy& p) { p.provenance_json = "[1, 2]"; }, "provenance",
             "JSON object"}),
    test::CaseName());

TEST(PolicyValidate, AcceptsValidPolicies) {
  EXPECT_NO_THROW(validate(valid_cartpole(), cartpole_spec()));
  EXPECT_EQ(validation_error(valid_ib(), ib_spec()), std::nullopt);
}

TEST(PolicyValidate, AcceptsRuleBasesInAnyActionOrder) {
  Policy policy = valid_ib();
  std::swap(policy.rule_bases[0], policy.rule_bases[2]);
  EXPECT_EQ(validation_error(policy, ib_spec()), std::nullopt);
}

TEST(PolicyValidate, LimitsAreConfigurable) {
  Limits limits;
  limits.max_rules_per_base = 2;
  const auto message = validation_error(valid_cartpole(), cartpole_spec(), limits);
  ASSERT_TRUE(message.has_value());
  EXPECT_EQ(*message, "rule_bases[0].rules: 3 rules exceed the limit of 2");
}

TEST(PolicyValidate, CompileRejectsInvalidPolicy) {
  Policy policy = valid_cartpole();
  policy.rule_bases[0].rules[1].dims[0].sigma = -1.0;
  EXPECT_THROW(CompiledPolicy::compile(policy, cartpole_spec()), ValidationError);
}

}  // namespace
}  // namespace fuzzyrl::policy
