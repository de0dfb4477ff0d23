// Policy intake (bad policies are rejected with a reason, the active one stays) and
// the Policy <-> msg::Policy conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>

#include "rt_controller/controller/policy_intake.hpp"
#include "idl/policy_msg.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tests/controller/test_util.hpp"

namespace fuzzyrl::controller {
namespace {

std::string rejection(PolicyIntake& intake, const policy::Policy& p) {
  auto r = intake.admit(p, 0);
  if (auto* rej = std::get_if<Rejection>(&r)) {
    EXPECT_EQ(rej->version, p.version);
    return rej->reason;
  }
  return "";
}

// The controller's plant id is the plant nodes' (idl/plant_ids.hpp): a plant without
// one is refused, where it used to become id 0 and every observation was dropped.
TEST(ControllerIntake, PlantIdsAreTheSharedOnesAndAnUnknownPlantIsRefused) {
  EXPECT_EQ(dds::plant_id("cartpole"), msg::kPlantCartpole);
  EXPECT_EQ(dds::plant_id("ib"), msg::kPlantIb);
  EXPECT_THROW(dds::plant_id("acrobot"), std::invalid_argument);
}

TEST(ControllerIntake, AcceptsAndRaisesTheVersionFloor) {
  PolicyIntake intake(policy::cartpole_spec(), 1);
  auto r = intake.admit(test::random_cartpole(1, 5), 123);
  ASSERT_TRUE(std::holds_alternative<std::unique_ptr<ActivePolicy>>(r));
  const auto& a = std::get<std::unique_ptr<ActivePolicy>>(r);
  EXPECT_EQ(a->version, 5u);
  EXPECT_EQ(a->offered_ns, 123);
  EXPECT_EQ(intake.highest_accepted(), 5u);
  EXPECT_NE(rejection(intake, test::random_cartpole(2, 5)).find("version"), std::string::npos);
  EXPECT_NE(rejection(intake, test::random_cartpole(2, 4)).find("not newer"), std::string::npos);
  EXPECT_EQ(rejection(intake, test::random_cartpole(2, 6)), "");
}

TEST(ControllerIntake, RejectsHostileSamplesWithAReason) {
  PolicyIntake intake(policy::cartpole_spec(), 1);
  auto wrong_plant = test::random_cartpole(3, 10);
  wrong_plant.plant = "ib";
  EXPECT_NE(rejection(intake, wrong_plant).find("plant"), std::string::npos);

  auto nan_center = test::random_cartpole(3, 11);
  nan_center.rule_bases[0].rules[0].dims[0].center = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(rejection(intake, nan_center).find("center"), std::string::npos);

  auto bad_sigma = test::random_cartpole(3, 12);
  bad_sigma.rule_bases[0].rules[0].dims[0].sigma = -1.0;
  EXPECT_NE(rejection(intake, bad_sigma).find("sigma"), std::string::npos);

  auto unknown_input = test::random_cartpole(3, 13);
  unknown_input.rule_bases[0].rules[0].dims[0].input = "theta@3";
  EXPECT_FALSE(rejection(intake, unknown_input).empty());

  auto huge = test::random_cartpole(3, 14);
  huge.rule_bases[0].rules.resize(100000, huge.rule_bases[0].rules[0]);
  EXPECT_FALSE(rejection(intake, huge).empty());

  auto no_bases = test::random_cartpole(3, 15);
  no_bases.rule_bases.clear();
  EXPECT_FALSE(rejection(intake, no_bases).empty());

  EXPECT_EQ(intake.highest_accepted(), 0u) << "no rejected policy may raise the version floor";
  EXPECT_EQ(rejection(intake, test::random_cartpole(3, 16)), "");
}

TEST(ControllerIntake, RejectsLagsTheWindowCannotSupply) {
  PolicyIntake intake(policy::ib_spec(), 10);  // a window of 10 steps: lags 0..9
  policy::RandomPolicyOptions o;
  o.inputs = {"v@0", "c@13"};
  o.inputs_per_rule = 2;
  o.version = 1;
  const auto p = policy::random_policy(policy::ib_spec(), 4, o);
  EXPECT_NE(rejection(intake, p).find("lag 13"), std::string::npos);
  o.inputs = {"v@0", "c@9"};
  o.version = 2;
  EXPECT_EQ(rejection(intake, policy::random_policy(policy::ib_spec(), 4, o)), "");
}

TEST(ControllerPolicyMsg, RoundTripIsExact) {
  policy::RandomPolicyOptions o;
  o.version = 42;
  o.rules_per_base = 5;
  o.inputs_per_rule = 7;
  auto p = policy::random_policy(policy::ib_spec(), 9, o);
  p.provenance_json = R"({"method":"test"})";
  const auto back = dds::from_msg(dds::to_msg(p));
  EXPECT_EQ(back.plant, p.plant);
  EXPECT_EQ(back.version, p.version);
  EXPECT_EQ(back.provenance_json, p.provenance_json);
  ASSERT_EQ(back.rule_bases.size(), p.rule_bases.size());
  for (std::size_t b = 0; b < p.rule_bases.size(); ++b) {
    EXPECT_EQ(back.rule_bases[b].action, p.rule_bases[b].action);
    EXPECT_EQ(back.rule_bases[b].alpha, p.rule_bases[b].alpha);
    ASSERT_EQ(back.rule_bases[b].rules.size(), p.rule_bases[b].rules.size());
    for (std::size_t r = 0; r < p.rule_bases[b].rules.size(); ++r) {
      const auto& x = back.rule_bases[b].rules[r];
      const auto& y = p.rule_bases[b].rules[r];
      EXPECT_EQ(x.output, y.output);
      ASSERT_EQ(x.dims.size(), y.dims.size());
      for (std::size_t d = 0; d < y.dims.size(); ++d) {
        EXPECT_EQ(x.dims[d].input, y.dims[d].input);
        EXPECT_EQ(x.dims[d].center, y.dims[d].center);
        EXPECT_EQ(x.dims[d].sigma, y.dims[d].sigma);
      }
    }
  }
}

TEST(ControllerPolicyMsg, CarriesTheUniformRandomKindAndRefusesAnUnknownOne) {
  const auto p = policy::uniform_random_policy("cartpole", 77, 3);
  auto m = dds::to_msg(p);
  EXPECT_EQ(m.kind().to_string(), "uniform_random");
  const auto back = dds::from_msg(m);
  EXPECT_EQ(back.kind, policy::PolicyKind::kUniformRandom);
  EXPECT_EQ(back.random_seed, 77u);
  EXPECT_TRUE(back.rule_bases.empty());
  // A fuzzy policy travels as "fuzzy"; an empty kind (an older writer) reads as fuzzy.
  auto fuzzy = dds::to_msg(test::random_cartpole(1, 1));
  EXPECT_EQ(fuzzy.kind().to_string(), "fuzzy");
  fuzzy.kind("");
  EXPECT_EQ(dds::from_msg(fuzzy).kind, policy::PolicyKind::kFuzzy);
  m.kind("brownian");
  try {
    dds::from_msg(m);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown kind 'brownian'"), std::string::npos) << e.what();
  }
}

TEST(ControllerPolicyMsg, RefusesWhatDoesNotFitInsteadOfTruncating) {
  auto p = test::random_cartpole(1, 1);
  p.provenance_json = std::string(2000, 'x');
  EXPECT_THROW(dds::to_msg(p), std::invalid_argument);
  p = test::random_cartpole(1, 1);
  p.rule_bases[0].rules[0].dims[0].input = std::string(40, 'a');
  try {
    dds::to_msg(p);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rule_bases[0].rules[0].dims[0].input"), std::string::npos);
  }
}

}  // namespace
}  // namespace fuzzyrl::controller
