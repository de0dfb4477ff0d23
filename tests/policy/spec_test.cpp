// Plant specs and the paper's complexity measure (Table 1).
#include <gtest/gtest.h>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::policy {
namespace {

Rule rule_over(const std::vector<std::string>& inputs) {
  Rule rule;
  for (const auto& input : inputs) rule.dims.push_back(Membership{input, 0.0, 1.0});
  return rule;
}

TEST(PolicySpec, CartpoleHasFourInputsAndForceAction) {
  const PlantSpec& spec = cartpole_spec();
  EXPECT_EQ(spec.name, "cartpole");
  EXPECT_EQ(spec.inputs, (std::vector<std::string>{"theta", "theta_dot", "rho", "rho_dot"}));
  ASSERT_EQ(spec.actions.size(), 1u);
  EXPECT_EQ(spec.actions[0].name, "force");
  EXPECT_EQ(spec.actions[0].low, -30.0);
  EXPECT_EQ(spec.actions[0].high, 30.0);
  EXPECT_EQ(spec.input_index("rho"), 2);
  EXPECT_EQ(spec.input_index("p"), -1);  // the alias is the IB's only
  EXPECT_EQ(spec.input_index("Theta"), -1);
}

TEST(PolicySpec, IbIndexesLaggedInputsAs6kPlusJ) {
  const PlantSpec& spec = ib_spec();
  ASSERT_EQ(spec.inputs.size(), 180u);
  EXPECT_EQ(spec.history, 30);
  EXPECT_EQ(spec.input_index("v@0"), 0);
  EXPECT_EQ(spec.input_index("f@0"), 5);
  EXPECT_EQ(spec.input_index("c@13"), 6 * 13 + 4);
  EXPECT_EQ(spec.input_index("f@29"), 179);
  EXPECT_EQ(spec.input_index("v@30"), -1);
  EXPECT_EQ(spec.input_index("p"), spec.input_index("p@0"));
  ASSERT_EQ(spec.actions.size(), 3u);
  EXPECT_EQ(spec.actions[2].name, "delta_h");
}

TEST(PolicySpec, FindsPlantsByName) {
  EXPECT_EQ(find_plant_spec("cartpole"), &cartpole_spec());
  EXPECT_EQ(find_plant_spec("ib"), &ib_spec());
  EXPECT_EQ(find_plant_spec("pendulum"), nullptr);
}

// The paper's FPSRL cart-pole structure: two rules over the four inputs, one alpha.
TEST(PolicyComplexity, TwoRulesOverFourInputsIs63) {
  Policy policy;
  policy.plant = "cartpole";
  RuleBase base{"force", 1.0, {}};
  base.rules = {rule_over(cartpole_spec().inputs), rule_over(cartpole_spec().inputs)};
  policy.rule_bases = {base};
  EXPECT_EQ(complexity(policy), 63);
}

// The paper's IB structures: three rule bases, two rules each over 1, 2, 3, 4 inputs.
TEST(PolicyComplexity, IbStructuresAre99To189) {
  const std::vector<std::string> inputs{"v@0", "g@0", "h@0", "p"};
  const int expected[] = {99, 129, 159, 189};
  for (std::size_t k = 1; k <= 4; ++k) {
    Policy policy;
    policy.plant = "ib";
    const std::vector<std::string> used(inputs.begin(), inputs.begin() + static_cast<long>(k));
    for (const char* action : {"delta_v", "delta_g", "delta_h"}) {
      policy.rule_bases.push_back(RuleBase{action, 1.0, {rule_over(used), rule_over(used)}});
    }
    EXPECT_EQ(complexity(policy), expected[k - 1]) << k << " inputs";
  }
}

TEST(PolicyComplexity, RuleWithoutDimensionsCosts11) {
  Policy policy;
  policy.plant = "cartpole";
  policy.rule_bases = {RuleBase{"force", 1.0, {Rule{{}, 0.5}}}};
  EXPECT_EQ(complexity(policy), 1 + 11);
}

}  // namespace
}  // namespace fuzzyrl::policy
