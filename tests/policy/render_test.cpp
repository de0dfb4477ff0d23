// Human rendering: rules read as an engineer would say them.
#include <gtest/gtest.h>

#include "rt_controller/policy/render.hpp"

namespace fuzzyrl::policy {
namespace {

Policy example() {
  Policy policy;
  policy.plant = "cartpole";
  policy.version = 7;
  policy.rule_bases = {RuleBase{"force", 1.5,
                                {Rule{{{"theta", 3.05, 0.41}, {"rho", 0.10, 1.9}}, 0.83},
                                 Rule{{{"theta_dot", -0.004, 2.5}}, -0.5}, Rule{{}, 0.0}}}};
  return policy;
}

TEST(PolicyRender, RuleReadsLikeTheIssueExample) {
  EXPECT_EQ(rule_text(example().rule_bases[0].rules[0], "force"),
            "IF theta is about 3.05 (\u00b10.41) AND rho is about 0.10 (\u00b11.9) THEN force +0.83");
  EXPECT_EQ(rule_text(example().rule_bases[0].rules[1], "force"),
            "IF theta_dot is about -0.004 (\u00b12.5) THEN force -0.50");
  EXPECT_EQ(rule_text(example().rule_bases[0].rules[2], "force"), "ALWAYS force +0.00");
}

TEST(PolicyRender, TextShowsComplexityAndInputsUsed) {
  const std::string text = render_text(example(), cartpole_spec());
  EXPECT_NE(text.find("complexity: 49"), std::string::npos) << text;  // 1 + (11 + 10) + (11 + 5) + 11
  EXPECT_NE(text.find("inputs used: theta, theta_dot, rho\n"), std::string::npos) << text;
  EXPECT_NE(text.find("rule 1: IF theta is about 3.05"), std::string::npos) << text;
  EXPECT_NE(text.find("range [-30, 30]"), std::string::npos) << text;
}

TEST(PolicyRender, UsedInputsAreCanonicalNamesInSpecOrder) {
  Policy policy;
  policy.plant = "ib";
  for (const char* action : {"delta_v", "delta_g", "delta_h"}) {
    policy.rule_bases.push_back(RuleBase{action, 1.0, {Rule{{{"c@13", 1.0, 1.0}, {"p", 1.0, 1.0}}, 0.1}}});
  }
  EXPECT_EQ(used_input_names(policy, ib_spec()), (std::vector<std::string>{"p@0", "c@13"}));
  const std::string json = render_json(policy, ib_spec());
  EXPECT_NE(json.find(R"("inputs_used":["p@0","c@13"])"), std::string::npos) << json;
  EXPECT_NE(json.find(R"("max_lag":13)"), std::string::npos) << json;
  EXPECT_NE(json.find(R"("complexity":66)"), std::string::npos) << json;
}

}  // namespace
}  // namespace fuzzyrl::policy
