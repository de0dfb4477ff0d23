// FPSRL's flat parameter vector: the paper's layout and sizes, bounds from data,
// round trips, and the complexities of the paper's rule structures.
#include "trainer/fpsrl/encoding.hpp"

#include <array>
#include <span>

#include <gtest/gtest.h>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::trainer {
namespace {

std::vector<ValueRange> cartpole_ranges() {
  return {{-3.14, 3.14}, {-10.0, 10.0}, {-2.0, 2.0}, {-5.0, 5.0}};
}

// Every IB input v@k gets the range of v, etc.: the ranges repeat every 6 inputs.
std::vector<ValueRange> ib_ranges() {
  const std::vector<ValueRange> obs{{0, 100}, {0, 100}, {0, 100}, {10, 100}, {0, 300}, {0, 2}};
  std::vector<ValueRange> all;
  for (int k = 0; k < 30; ++k) all.insert(all.end(), obs.begin(), obs.end());
  return all;
}

TEST(EncodingTest, CartpoleComplexitiesMatchThePaper) {
  const std::vector<std::pair<std::size_t, int>> expected{{2, 63}, {4, 125}, {6, 187}, {8, 249}};
  for (const auto& [rules, complexity] : expected) {
    const FlatEncoding enc(policy::cartpole_spec(), cartpole_layout(rules), cartpole_ranges());
    EXPECT_EQ(enc.complexity(), complexity) << rules << " rules";
    // The paper's vector size (2D + 1) C + 1 with D = 4.
    EXPECT_EQ(enc.dimension(), 9 * rules + 1);
    // And the decoded policy agrees with the policy library's own count.
    const std::vector<double> x(enc.bounds().low);
    EXPECT_EQ(policy::complexity(enc.decode(x)), complexity);
  }
}

TEST(EncodingTest, IbComplexitiesMatchThePaper) {
  const std::vector<std::vector<std::string>> lists{
      {"f@0", "v@7", "c@13", "h@0"}, {"c@0", "f@1", "c@15", "p"}, {"h@4", "p", "h@10", "h@0"}};
  const std::vector<int> expected{99, 129, 159, 189};
  for (std::size_t k = 1; k <= 4; ++k) {
    const FlatEncoding enc(policy::ib_spec(), ib_layout(lists, k), ib_ranges());
    EXPECT_EQ(enc.complexity(), expected[k - 1]) << "top " << k;
    EXPECT_EQ(enc.dimension(), 3 * ((2 * k + 1) * 2 + 1));
  }
  EXPECT_THROW(ib_layout(lists, 5), std::invalid_argument);
  EXPECT_THROW(ib_layout({lists[0], lists[1]}, 1), std::invalid_argument);
}

TEST(EncodingTest, VectorFollowsThePaperOrderAndDataBounds) {
  const FlatEncoding enc(policy::cartpole_spec(), cartpole_layout(2), cartpole_ranges());
  const PsoBounds& b = enc.bounds();
  // Rule 0: centres of theta..rho_dot, then their sigmas, then the output.
  EXPECT_EQ(enc.parameter_name(0), "force.rule[0].center(theta)");
  EXPECT_DOUBLE_EQ(b.low[0], -3.14);
  EXPECT_DOUBLE_EQ(b.high[1], 10.0);
  EXPECT_EQ(enc.parameter_name(4), "force.rule[0].sigma(theta)");
  EXPECT_DOUBLE_EQ(b.low[4], 0.02 * 6.28);
  EXPECT_DOUBLE_EQ(b.high[5], 20.0);
  EXPECT_EQ(enc.parameter_name(8), "force.rule[0].output");
  EXPECT_DOUBLE_EQ(b.low[8], -1.0);
  EXPECT_DOUBLE_EQ(b.high[8], 1.0);
  EXPECT_EQ(enc.parameter_name(9), "force.rule[1].center(theta)");
  EXPECT_EQ(enc.parameter_name(18), "force.alpha");
  EXPECT_DOUBLE_EQ(b.low[18], 0.1);
  EXPECT_DOUBLE_EQ(b.high[18], 10.0);
}

TEST(EncodingTest, DecodeEncodeRoundTripAndDecodedPoliciesValidate) {
  const std::vector<std::vector<std::string>> lists{{"f@0", "v@7"}, {"c@0", "p"}, {"h@4", "h@10"}};
  const FlatEncoding enc(policy::ib_spec(), ib_layout(lists, 2), ib_ranges());
  std::vector<double> x(enc.dimension());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k % 7) / 7.0;
    x[k] = enc.bounds().low[k] + t * (enc.bounds().high[k] - enc.bounds().low[k]);
  }
  const policy::Policy p = enc.decode(x);
  EXPECT_NO_THROW(policy::validate(p, policy::ib_spec()));
  ASSERT_EQ(p.rule_bases.size(), 3u);
  EXPECT_EQ(p.rule_bases[1].rules[0].dims[1].input, "p");
  EXPECT_EQ(enc.encode(p), x);
}

TEST(EncodingTest, ConstantInputIsWidenedSoTheBoxIsNotEmpty) {
  auto ranges = cartpole_ranges();
  ranges[3] = {0.0, 0.0};
  const FlatEncoding enc(policy::cartpole_spec(), cartpole_layout(2), ranges);
  EXPECT_DOUBLE_EQ(enc.bounds().low[3], -0.5);
  EXPECT_DOUBLE_EQ(enc.bounds().high[3], 0.5);
  EXPECT_GT(enc.bounds().low[7], 0.0);
}

TEST(EncodingTest, RejectsLayoutsThatDoNotFitThePlant) {
  auto layout = cartpole_layout(2);
  layout.bases[0].inputs.push_back("theta");
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), layout, cartpole_ranges()), std::invalid_argument);
  layout = cartpole_layout(2);
  layout.bases[0].inputs[1] = "omega";
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), layout, cartpole_ranges()), std::invalid_argument);
  layout = cartpole_layout(0);
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), layout, cartpole_ranges()), std::invalid_argument);
  EXPECT_THROW(FlatEncoding(policy::ib_spec(), cartpole_layout(2), ib_ranges()), std::invalid_argument);
  auto bad = cartpole_ranges();
  bad[0] = {1.0, -1.0};
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), cartpole_layout(2), bad), std::invalid_argument);
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), cartpole_layout(2), {}), std::invalid_argument);
}

TEST(EncodingTest, EncodeRejectsOtherStructuresAndDecodeWrongSizes) {
  const FlatEncoding enc(policy::cartpole_spec(), cartpole_layout(2), cartpole_ranges());
  const FlatEncoding four(policy::cartpole_spec(), cartpole_layout(4), cartpole_ranges());
  const policy::Policy p4 = four.decode(four.bounds().high);
  EXPECT_THROW(enc.encode(p4), std::invalid_argument);
  EXPECT_THROW(enc.decode(four.bounds().high), std::invalid_argument);
  EXPECT_EQ(observation_of_input("c@13"), "c");
  EXPECT_EQ(observation_of_input("theta"), "theta");
}

// Mirrored pairs: half the parameters, an ordinary policy of the full size and
// complexity, and the policy's force is odd in the state: pi(-s) = -pi(s).
TEST(EncodingTest, MirroredPairsHalveTheVectorAndGiveAnOddPolicy) {
  const FlatEncoding full(policy::cartpole_spec(), cartpole_layout(4), cartpole_ranges());
  const FlatEncoding mirrored(policy::cartpole_spec(), cartpole_layout(4, true), cartpole_ranges());
  EXPECT_EQ(mirrored.dimension(), 2u * 9u + 1u);
  EXPECT_EQ(mirrored.complexity(), full.complexity());
  std::vector<double> x(mirrored.dimension());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>((k * 3) % 11) / 11.0;
    x[k] = mirrored.bounds().low[k] + t * (mirrored.bounds().high[k] - mirrored.bounds().low[k]);
  }
  const policy::Policy p = mirrored.decode(x);
  ASSERT_EQ(p.rule_bases[0].rules.size(), 4u);
  EXPECT_EQ(policy::complexity(p), 125);
  EXPECT_EQ(mirrored.encode(p), x);
  const auto compiled = policy::CompiledPolicy::compile(p, policy::cartpole_spec());
  for (const std::array<double, 4>& s : {std::array<double, 4>{0.3, -1.0, 0.2, 0.5}, std::array<double, 4>{2.9, 4.0, -1.0, 0.0}}) {
    const std::array<double, 4> m{-s[0], -s[1], -s[2], -s[3]};
    double a = 0, b = 0;
    compiled.evaluate(s, std::span<double>(&a, 1));
    compiled.evaluate(m, std::span<double>(&b, 1));
    EXPECT_NEAR(a, -b, 1e-9);
  }
  // A policy whose second half is not the mirror of the first does not encode.
  policy::Policy q = p;
  q.rule_bases[0].rules[3].output += 0.1;
  EXPECT_THROW(mirrored.encode(q), std::invalid_argument);
  // Odd rule counts and asymmetric plants are refused.
  EXPECT_THROW(FlatEncoding(policy::cartpole_spec(), cartpole_layout(3, true), cartpole_ranges()), std::invalid_argument);
  PolicyLayout ib = ib_layout({{"f@0"}, {"c@0"}, {"h@4"}}, 1);
  for (RuleBaseLayout& b : ib.bases) b.mirrored = true;
  EXPECT_THROW(FlatEncoding(policy::ib_spec(), ib, ib_ranges()), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
