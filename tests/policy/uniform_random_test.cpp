// The uniform_random policy kind (the exploration policy of the paper's data sets):
// uniform actions in the action range, independent from step to step, reproducible from
// the seed, the same single-state and batched, no allocation, and every policy path
// (validation, JSON file, text, export) knows it.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/export.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/render.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

// Actions for n states that differ slightly (as a trajectory's states do).
std::vector<double> actions_over(const CompiledPolicy& compiled, const PlantSpec& spec, int n, double step) {
  std::vector<double> inputs(spec.inputs.size(), 0.25), action(spec.actions.size()), out;
  for (int i = 0; i < n; ++i) {
    inputs[0] = 0.1 + step * i;
    compiled.evaluate(inputs, action);
    out.insert(out.end(), action.begin(), action.end());
  }
  return out;
}

TEST(PolicyUniformRandom, ActionsAreUniformInTheRangeAndUncorrelated) {
  const auto compiled = CompiledPolicy::compile(uniform_random_policy("cartpole", 5, 1), cartpole_spec());
  EXPECT_TRUE(compiled.uniform_random());
  EXPECT_EQ(compiled.complexity(), 0);
  const auto a = actions_over(compiled, cartpole_spec(), 20000, 1e-9);
  std::vector<int> bins(10, 0);
  double mean = 0;
  for (double x : a) {
    ASSERT_GE(x, -30.0);
    ASSERT_LT(x, 30.0);
    ++bins[static_cast<int>((x + 30.0) / 6.0)];
    mean += x;
  }
  mean /= static_cast<double>(a.size());
  // 2,000 expected per bin, binomial sd ~42: +-250 is about 6 sd.
  for (int b : bins) {
    EXPECT_GT(b, 1750) << ::testing::PrintToString(bins);
    EXPECT_LT(b, 2250) << ::testing::PrintToString(bins);
  }
  EXPECT_NEAR(mean, 0.0, 1.0);  // sd of the mean 17.3 / sqrt(20000) = 0.12
  double num = 0, den = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) num += (a[i] - mean) * (a[i + 1] - mean);
  for (double x : a) den += (x - mean) * (x - mean);
  EXPECT_LT(std::abs(num / den), 0.03);  // sd ~0.007
}

TEST(PolicyUniformRandom, SeedAndStateDecideTheAction) {
  const auto a = CompiledPolicy::compile(uniform_random_policy("cartpole", 5, 1), cartpole_spec());
  const auto b = CompiledPolicy::compile(uniform_random_policy("cartpole", 5, 2), cartpole_spec());
  const auto c = CompiledPolicy::compile(uniform_random_policy("cartpole", 6, 1), cartpole_spec());
  EXPECT_EQ(actions_over(a, cartpole_spec(), 50, 0.01), actions_over(b, cartpole_spec(), 50, 0.01));
  EXPECT_NE(actions_over(a, cartpole_spec(), 50, 0.01), actions_over(c, cartpole_spec(), 50, 0.01));
  // -0.0 and +0.0 are the same state.
  double x = 0, y = 0;
  a.evaluate(std::vector<double>{0.0, 1.0, 2.0, 3.0}, std::span<double>(&x, 1));
  a.evaluate(std::vector<double>{-0.0, 1.0, 2.0, 3.0}, std::span<double>(&y, 1));
  EXPECT_EQ(x, y);
}

TEST(PolicyUniformRandom, IbActionsAreIndependentPerDimensionAndReadOnlyTheNewestStep) {
  const auto compiled = CompiledPolicy::compile(uniform_random_policy("ib", 3, 1), ib_spec());
  EXPECT_EQ(compiled.max_lag(), 0);  // no history window needed
  EXPECT_EQ(compiled.used_inputs(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  std::vector<double> inputs(180, 0.5), act(3), again(3);
  compiled.evaluate(inputs, act);
  EXPECT_NE(act[0], act[1]);
  EXPECT_NE(act[1], act[2]);
  for (double v : act) {
    EXPECT_GE(v, -1.0);
    EXPECT_LT(v, 1.0);
  }
  inputs[179] = 99.0;  // an old lag does not change the draw
  compiled.evaluate(inputs, again);
  EXPECT_EQ(act, again);
}

TEST(PolicyUniformRandom, BatchEqualsSingleStateWithoutAllocating) {
  const auto compiled = CompiledPolicy::compile(uniform_random_policy("ib", 8, 1), ib_spec());
  std::vector<double> states(150 * 180);
  for (std::size_t i = 0; i < states.size(); ++i) states[i] = std::sin(0.37 * static_cast<double>(i));
  std::vector<double> batch(150 * 3), single(3), scratch(compiled.batch_scratch_size(150));
  const test_support::AllocationGuard guard;
  compiled.evaluate_batch(states.data(), 150, 180, batch.data(), scratch);
  EXPECT_EQ(guard.allocations(), 0);
  for (std::size_t i = 0; i < 150; ++i) {
    compiled.evaluate(std::span<const double>(states.data() + i * 180, 180), single);
    for (std::size_t a = 0; a < 3; ++a) EXPECT_EQ(batch[i * 3 + a], single[a]);
  }
}

TEST(PolicyUniformRandom, FileRoundTripAndClearErrors) {
  const Policy p = uniform_random_policy("cartpole", 12345678901234ULL, 4);
  const std::string text = to_json(p);
  EXPECT_NE(text.find("\"kind\": \"uniform_random\""), std::string::npos);
  const Policy back = parse_policy(text);
  EXPECT_EQ(back.kind, PolicyKind::kUniformRandom);
  EXPECT_EQ(back.random_seed, 12345678901234ULL);
  EXPECT_EQ(back.version, 4u);
  EXPECT_TRUE(back.rule_bases.empty());
  EXPECT_EQ(to_json(back), text);

  const std::string head = R"({"format":"fuzzyrl.policy","format_version":1,"plant":"cartpole","version":1,)";
  auto error_of = [](const std::string& doc) {
    try {
      parse_policy(doc);
    } catch (const ValidationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(head + R"("kind":"gaussian_noise","rule_bases":[]})").find("kind: unknown kind 'gaussian_noise'"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"("kind":"uniform_random"})").find("random_seed: missing"), std::string::npos);
  EXPECT_NE(error_of(head + R"("kind":"uniform_random","random_seed":-1})").find("random_seed"), std::string::npos);
  EXPECT_NE(error_of(head + R"("random_seed":3,"rule_bases":[]})").find("only a uniform_random policy"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"("kind":"uniform_random","random_seed":3,"rule_bases":[{"action":"force","alpha":1,"rules":[{"output":0,"dims":[]}]}]})")
                .find("rule_bases: a uniform_random policy has no rule bases"),
            std::string::npos);
  // A fuzzy policy still needs its rule bases.
  EXPECT_NE(error_of(head + R"("kind":"fuzzy"})").find("rule_bases: missing"), std::string::npos);
}

TEST(PolicyUniformRandom, TextSaysWhatItDoesAndExportRefuses) {
  const Policy p = uniform_random_policy("cartpole", 7, 2);
  const std::string text = render_text(p, cartpole_spec());
  EXPECT_NE(text.find("uniformly random actions (no rules), seed 7"), std::string::npos) << text;
  EXPECT_NE(text.find("force uniform in [-30, 30)"), std::string::npos) << text;
  EXPECT_NE(render_json(p, cartpole_spec()).find("\"kind\":\"uniform_random\""), std::string::npos);
  EXPECT_THROW(export_fll(p, cartpole_spec()), ValidationError);
  EXPECT_THROW(export_fcl(p, cartpole_spec()), ValidationError);
}

}  // namespace
}  // namespace fuzzyrl::policy
