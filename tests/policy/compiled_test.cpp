// CompiledPolicy: exact evaluation, batch == single state, underflow, no allocation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/random_policy.hpp"

namespace fuzzyrl::policy {
namespace {

double gaussian(double x, double c, double s) { return std::exp(-(x - c) * (x - c) / (2 * s * s)); }

TEST(PolicyCompiled, EvaluatesThePapersFormula) {
  Policy policy;
  policy.plant = "cartpole";
  policy.rule_bases = {RuleBase{
      "force", 1.7, {Rule{{{"theta", 0.5, 0.4}, {"rho", -1.0, 2.0}}, 0.8}, Rule{{{"theta_dot", 1.0, 0.7}}, -0.3}}}};
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, cartpole_spec());
  const std::vector<double> x{0.2, -0.4, 0.3, 9.0};  // theta, theta_dot, rho, rho_dot
  const double m0 = gaussian(0.2, 0.5, 0.4) * gaussian(0.3, -1.0, 2.0);
  const double m1 = gaussian(-0.4, 1.0, 0.7);
  const double average = (m0 * 0.8 + m1 * -0.3) / (m0 + m1);
  double got_average = 0.0;
  double got_action = 0.0;
  compiled.weighted_average(x, std::span<double>(&got_average, 1));
  compiled.evaluate(x, std::span<double>(&got_action, 1));
  EXPECT_NEAR(got_average, average, 1e-15);
  EXPECT_NEAR(got_action, 30.0 * std::tanh(1.7 * average), 1e-12);
  EXPECT_EQ(compiled.used_inputs(), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(compiled.max_lag(), 0);
  EXPECT_EQ(compiled.complexity(), 1 + 21 + 16);
  EXPECT_EQ(compiled.input_count(), 4u);
  EXPECT_EQ(compiled.action_count(), 1u);
}

TEST(PolicyCompiled, RuleWithoutDimensionsHasActivationOne) {
  Policy policy;
  policy.plant = "cartpole";
  policy.rule_bases = {RuleBase{"force", 1.0, {Rule{{}, 0.6}, Rule{{{"theta", 0.0, 1.0}}, -0.2}}}};
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, cartpole_spec());
  const std::vector<double> x{1.0, 0.0, 0.0, 0.0};
  double average = 0.0;
  compiled.weighted_average(x, std::span<double>(&average, 1));
  const double m = gaussian(1.0, 0.0, 1.0);
  EXPECT_NEAR(average, (0.6 - 0.2 * m) / (1.0 + m), 1e-15);
}

// Actions follow the plant's action order and range, whatever the file's base order.
TEST(PolicyCompiled, IbActionsInSpecOrderWithLagsAndAlias) {
  Policy policy;
  policy.plant = "ib";
  policy.rule_bases = {RuleBase{"delta_h", 1.0, {Rule{{{"c@13", 0.0, 1.0}}, 0.3}}},
                       RuleBase{"delta_v", 1.0, {Rule{{{"p", 0.0, 1.0}}, -0.5}}},
                       RuleBase{"delta_g", 2.0, {Rule{{}, 0.1}}}};
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, ib_spec());
  EXPECT_EQ(compiled.max_lag(), 13);
  EXPECT_EQ(compiled.used_inputs(), (std::vector<int>{3, 6 * 13 + 4}));
  std::vector<double> x(180, 0.0);
  std::vector<double> actions(3);
  compiled.evaluate(x, actions);
  EXPECT_DOUBLE_EQ(actions[0], std::tanh(-0.5));
  EXPECT_DOUBLE_EQ(actions[1], std::tanh(0.2));
  EXPECT_DOUBLE_EQ(actions[2], std::tanh(0.3));
}

// The batch path (blocked, transposed, vectorised) against the single-state path.
void expect_batch_matches_single(const PlantSpec& spec, std::size_t rules, std::size_t inputs, std::uint64_t seed) {
  RandomPolicyOptions options;
  options.rules_per_base = rules;
  options.inputs_per_rule = inputs;
  const CompiledPolicy compiled = CompiledPolicy::compile(random_policy(spec, seed, options), spec);
  const std::size_t n = 1000 + seed % 7;  // not a multiple of the block size
  const std::size_t stride = spec.inputs.size() + 3;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<double> states(n * stride);
  for (double& s : states) s = u(rng);
  std::vector<double> batch(n * compiled.action_count());
  compiled.evaluate_batch(states.data(), n, stride, batch.data());
  std::vector<double> single(compiled.action_count());
  for (std::size_t i = 0; i < n; ++i) {
    compiled.evaluate(std::span<const double>(states.data() + i * stride, spec.inputs.size()), single);
    for (std::size_t a = 0; a < single.size(); ++a) {
      ASSERT_NEAR(batch[i * single.size() + a], single[a], 1e-12) << "state " << i << " action " << a;
    }
  }
  // The column form (the fitness engine's) gives the batch path's values bit for bit,
  // also on a part of the columns starting mid-block (a segment of a task).
  std::vector<double> columns(spec.inputs.size() * n);
  for (std::size_t k = 0; k < spec.inputs.size(); ++k) {
    for (std::size_t i = 0; i < n; ++i) columns[k * n + i] = states[i * stride + k];
  }
  std::vector<double> out(compiled.action_count() * n);
  std::vector<double> scratch(compiled.column_scratch_size());
  for (const std::size_t first : {std::size_t{0}, std::size_t{37}}) {
    std::vector<const double*> in(spec.inputs.size());
    for (std::size_t k = 0; k < in.size(); ++k) in[k] = columns.data() + k * n + first;
    std::vector<double*> act(compiled.action_count());
    for (std::size_t a = 0; a < act.size(); ++a) act[a] = out.data() + a * n + first;
    compiled.evaluate_columns(in.data(), n - first, act.data(), scratch);
    for (std::size_t i = first; i < n; ++i) {
      for (std::size_t a = 0; a < act.size(); ++a) {
        ASSERT_EQ(out[a * n + i], batch[i * act.size() + a]) << "state " << i << " action " << a << " from " << first;
      }
    }
  }
}

TEST(PolicyCompiled, BatchAgreesWithSingleStateCartpole) {
  for (std::size_t rules : {1u, 2u, 4u, 8u, 32u}) expect_batch_matches_single(cartpole_spec(), rules, 4, rules);
  expect_batch_matches_single(cartpole_spec(), 5, 1, 99);
}

TEST(PolicyCompiled, BatchAgreesWithSingleStateIb) {
  for (std::size_t rules : {2u, 8u, 64u}) expect_batch_matches_single(ib_spec(), rules, 12, rules + 100);
  expect_batch_matches_single(ib_spec(), 3, 180, 7);
}

// Far from every centre each activation underflows to 0; the average must still be
// the most active rule's output rather than 0/0.
TEST(PolicyCompiled, UnderflowFallsBackToMostActiveRule) {
  Policy policy;
  policy.plant = "cartpole";
  policy.rule_bases = {RuleBase{"force", 1.0, {Rule{{{"theta", 0.0, 0.01}}, 0.7}, Rule{{{"theta", 1.0, 0.01}}, -0.4}}}};
  const CompiledPolicy compiled = CompiledPolicy::compile(policy, cartpole_spec());
  const std::vector<double> x{50.0, 0.0, 0.0, 0.0};  // nearer to rule 1's centre
  double average = 0.0;
  compiled.weighted_average(x, std::span<double>(&average, 1));
  EXPECT_DOUBLE_EQ(average, -0.4);
  double batch = 0.0;
  compiled.evaluate_batch(x.data(), 1, 4, &batch);
  EXPECT_DOUBLE_EQ(batch, 30.0 * std::tanh(-0.4));
  // Infinitely far from both: equal weights, not NaN.
  const std::vector<double> far{1e300, 0.0, 0.0, 0.0};
  compiled.weighted_average(far, std::span<double>(&average, 1));
  EXPECT_DOUBLE_EQ(average, (0.7 - 0.4) / 2.0);
}

TEST(PolicyCompiled, NanInputGivesNanAction) {
  const CompiledPolicy compiled = CompiledPolicy::compile(random_policy(cartpole_spec(), 1), cartpole_spec());
  const std::vector<double> x{std::nan(""), std::nan(""), std::nan(""), std::nan("")};
  double action = 0.0;
  compiled.evaluate(x, std::span<double>(&action, 1));
  EXPECT_TRUE(std::isnan(action));
}

TEST(PolicyCompiled, BatchRejectsSmallScratchAndStride) {
  const CompiledPolicy compiled = CompiledPolicy::compile(random_policy(cartpole_spec(), 1), cartpole_spec());
  std::vector<double> states(100 * 4, 0.0);
  std::vector<double> actions(100);
  std::vector<double> scratch(compiled.batch_scratch_size(100) - 1);
  EXPECT_THROW(compiled.evaluate_batch(states.data(), 100, 4, actions.data(), scratch), std::invalid_argument);
  scratch.resize(compiled.batch_scratch_size(100));
  EXPECT_THROW(compiled.evaluate_batch(states.data(), 100, 3, actions.data(), scratch), std::invalid_argument);
  EXPECT_NO_THROW(compiled.evaluate_batch(states.data(), 100, 4, actions.data(), scratch));
  EXPECT_NO_THROW(compiled.evaluate_batch(states.data(), 0, 4, actions.data(), std::span<double>()));
}

TEST(PolicyCompiled, EvaluateAndBatchWithScratchDoNotAllocate) {
  RandomPolicyOptions options;
  options.rules_per_base = 8;
  options.inputs_per_rule = 12;
  const CompiledPolicy compiled = CompiledPolicy::compile(random_policy(ib_spec(), 3, options), ib_spec());
  std::vector<double> states(300 * 180, 0.5);
  std::vector<double> actions(300 * 3);
  std::vector<double> scratch(compiled.batch_scratch_size(300));
  const test_support::AllocationGuard guard;
  for (int i = 0; i < 100; ++i) {
    compiled.evaluate(std::span<const double>(states.data(), 180), std::span<double>(actions.data(), 3));
    compiled.weighted_average(std::span<const double>(states.data(), 180), std::span<double>(actions.data(), 3));
  }
  compiled.evaluate_batch(states.data(), 300, 180, actions.data(), scratch);
  EXPECT_EQ(guard.allocations(), 0);
}

}  // namespace
}  // namespace fuzzyrl::policy
