// The exploration policies in closed loop on the cart-pole library: valid, seeded, and
// their actions look like the paper's uniformly random ones (flat histogram, no lag-1
// correlation, full range); the lattice also keeps the cart velocity bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "plants/plant.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/validate.hpp"
#include "trainer/node/exploration.hpp"

namespace fuzzyrl::trainer {
namespace {

std::vector<double> closed_loop_actions(ExplorationKind kind, std::uint64_t seed, double* max_abs_rho_dot) {
  const auto policy = exploration_policy("cartpole", kind, seed, 7);
  const auto& spec = *policy::find_plant_spec("cartpole");
  const auto compiled = policy::CompiledPolicy::compile(policy, spec);
  const auto plant = plants::make_plant("cartpole");
  auto state = plant->make_state();
  std::vector<double> obs(4), act(1), out;
  *max_abs_rho_dot = 0;
  for (std::uint64_t ep = 0; ep < 30; ++ep) {
    plant->reset(*state, 1000 + ep);
    plant->observe(*state, obs);
    for (int k = 0; k < 200; ++k) {
      compiled.evaluate(obs, act);
      out.push_back(act[0]);
      plant->step(*state, act, obs);
      *max_abs_rho_dot = std::max(*max_abs_rho_dot, std::abs(obs[3]));
    }
  }
  return out;
}

TEST(IntegrationDemoExploration, IsValidSeededAndVersioned) {
  const auto a = exploration_policy("cartpole", ExplorationKind::kLattice, 3, 9);
  const auto b = exploration_policy("cartpole", ExplorationKind::kLattice, 3, 9);
  const auto c = exploration_policy("cartpole", ExplorationKind::kLattice, 4, 9);
  EXPECT_NO_THROW(policy::validate(a, *policy::find_plant_spec("cartpole")));
  EXPECT_EQ(a.version, 9u);
  ASSERT_EQ(a.rule_bases.size(), 1u);
  EXPECT_LE(a.rule_bases[0].rules.size(), 64u);  // the DDS type's bound
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.rule_bases[0].rules.size(); ++i) {
    same = same && a.rule_bases[0].rules[i].output == b.rule_bases[0].rules[i].output;
    differs = differs || a.rule_bases[0].rules[i].output != c.rule_bases[0].rules[i].output;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  EXPECT_THROW(exploration_policy("ib", ExplorationKind::kUniform, 1, 1), std::invalid_argument);
  EXPECT_THROW(parse_exploration("gaussian"), std::invalid_argument);
  EXPECT_EQ(parse_exploration(exploration_name(ExplorationKind::kLattice)), ExplorationKind::kLattice);
  const auto u = exploration_policy("cartpole", ExplorationKind::kUniform, 3, 9);
  EXPECT_EQ(u.kind, policy::PolicyKind::kUniformRandom);
  EXPECT_EQ(u.random_seed, 3u);
  EXPECT_EQ(u.version, 9u);
  EXPECT_NO_THROW(policy::validate(u, *policy::find_plant_spec("cartpole")));
}

// Forces over 10 bins of [-30, 30] N and their lag-1 autocorrelation.
struct ForceStats {
  std::vector<int> bins = std::vector<int>(10, 0);
  double lag1 = 0;
};
ForceStats force_stats(const std::vector<double>& a) {
  ForceStats st;
  double mean = 0;
  for (double x : a) {
    ++st.bins[static_cast<std::size_t>(std::clamp(static_cast<int>((x + 30.0) / 6.0), 0, 9))];
    mean += x;
  }
  mean /= static_cast<double>(a.size());
  double num = 0, den = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) num += (a[i] - mean) * (a[i + 1] - mean);
  for (double x : a) den += (x - mean) * (x - mean);
  st.lag1 = num / den;
  return st;
}

// On the real plant (Bullet), the default exploration gives i.i.d.-looking uniform
// forces: 6,000 actions, every bin near 600 (binomial sd ~23), lag-1 correlation ~0.
TEST(IntegrationDemoExploration, UniformActionsAreUniformAndIndependentInClosedLoop) {
  double max_rho_dot = 0;
  const auto a = closed_loop_actions(ExplorationKind::kUniform, 1, &max_rho_dot);
  ASSERT_EQ(a.size(), 6000u);
  const ForceStats st = force_stats(a);
  for (int b : st.bins) {
    EXPECT_GT(b, 450) << ::testing::PrintToString(st.bins);
    EXPECT_LT(b, 750) << ::testing::PrintToString(st.bins);
  }
  EXPECT_LT(std::abs(st.lag1), 0.05);  // sd ~0.013
}

TEST(IntegrationDemoExploration, LatticeActionsLookUniformlyRandom) {
  double max_rho_dot = 0;
  const auto a = closed_loop_actions(ExplorationKind::kLattice, 1, &max_rho_dot);
  ASSERT_EQ(a.size(), 6000u);
  const ForceStats st = force_stats(a);
  // Every bin within a factor 3 of the uniform 600 (measured on Bullet: the sparsest
  // bin holds about 210, see docs/notes/node.md).
  for (int b : st.bins) {
    EXPECT_GT(b, 200) << ::testing::PrintToString(st.bins);
    EXPECT_LT(b, 1800) << ::testing::PrintToString(st.bins);
  }
  EXPECT_LT(std::abs(st.lag1), 0.2);  // near 0
  // The cart velocity walls keep it in a swing-up's range.
  EXPECT_LT(max_rho_dot, 4.0);
}

}  // namespace
}  // namespace fuzzyrl::trainer
