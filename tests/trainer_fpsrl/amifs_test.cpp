// AMIFS on synthetic data where the relevant and the redundant features are known.
#include "trainer/fpsrl/amifs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fuzzyrl::trainer {
namespace {

// Uniform in [-1, 1) from a seeded stream (own mapping, same on every library).
struct Uniform {
  std::mt19937_64 rng;
  explicit Uniform(std::uint64_t seed) : rng(seed) {}
  double operator()() { return static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0; }
};

TEST(AmifsTest, EntropyAndMutualInformationOfKnownCases) {
  Uniform u(1);
  std::vector<double> x(4000), y(4000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = u();
    y[i] = u();
  }
  const Discretised dx = discretise_equal_frequency(x, 8);
  const Discretised dy = discretise_equal_frequency(y, 8);
  EXPECT_EQ(dx.bins, 8u);
  EXPECT_NEAR(entropy(dx), std::log(8.0), 1e-9);  // equal-frequency bins are uniform
  EXPECT_NEAR(mutual_information(dx, dx), entropy(dx), 1e-12);
  EXPECT_LT(mutual_information(dx, dy), 0.03);  // independent: only the plug-in bias
}

TEST(AmifsTest, TiedAndConstantValuesShareBins) {
  const std::vector<double> constant(100, 3.0);
  const Discretised c = discretise_equal_frequency(constant, 10);
  EXPECT_EQ(c.bins, 1u);
  EXPECT_DOUBLE_EQ(entropy(c), 0.0);
  // A two-valued variable (e.g. a saturated action) gets two bins, whatever B is.
  std::vector<double> two(100);
  for (std::size_t i = 0; i < two.size(); ++i) two[i] = i % 3 == 0 ? 1.0 : -1.0;
  const Discretised t = discretise_equal_frequency(two, 10);
  EXPECT_EQ(t.bins, 2u);
  for (std::size_t i = 0; i < two.size(); ++i) EXPECT_EQ(t.bin[i], two[i] > 0 ? 1 : 0);
}

// Features 0..9 independent uniform; 10 is a noisy copy of 3; 11 is constant.
// The target depends on 3 (strongly) and 7 (less); the rest is noise.
struct Synthetic {
  static constexpr std::size_t kFeatures = 12;
  std::size_t n = 3000;
  std::vector<double> x;
  std::vector<double> target;
  Synthetic() : x(n * kFeatures), target(n) {
    Uniform u(7);
    for (std::size_t i = 0; i < n; ++i) {
      double* row = &x[i * kFeatures];
      for (std::size_t f = 0; f < 10; ++f) row[f] = u();
      row[10] = row[3] + 0.02 * u();
      row[11] = 0.5;
      target[i] = std::tanh(3.0 * row[3]) + 0.7 * row[7] + 0.1 * u();
    }
  }
};

TEST(AmifsTest, SelectsRelevantFeaturesAndSkipsTheRedundantCopy) {
  const Synthetic data;
  const DiscretisedFeatures f = discretise_features(data.x, data.n, Synthetic::kFeatures, 10);
  const std::vector<AmifsStep> steps = amifs_select(f, data.target, AmifsOptions{10, 3});
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_TRUE(steps[0].feature == 3 || steps[0].feature == 10) << steps[0].feature;
  EXPECT_EQ(steps[1].feature, 7u);
  // Relevance alone would have taken the copy second: only the redundancy term
  // pushed it behind feature 7.
  const std::size_t copy = steps[0].feature == 3 ? 10 : 3;
  const std::vector<AmifsStep> all = amifs_select(f, data.target, AmifsOptions{10, Synthetic::kFeatures});
  double copy_relevance = 0.0;
  for (const auto& s : all) {
    if (s.feature == copy) copy_relevance = s.relevance;
  }
  EXPECT_GT(copy_relevance, steps[1].relevance);
  // The constant feature carries nothing and comes last.
  EXPECT_EQ(all.back().feature, 11u);
  EXPECT_DOUBLE_EQ(all.back().relevance, 0.0);
  // Scores are relevance minus redundancy as the header states.
  for (const auto& s : all) EXPECT_DOUBLE_EQ(s.score, s.relevance - s.redundancy);
}

TEST(AmifsTest, RejectsBadInput) {
  const std::vector<double> x{1.0, 2.0, std::nan(""), 4.0};
  EXPECT_THROW(discretise_features(x, 4, 1, 10), std::invalid_argument);
  EXPECT_THROW(discretise_features(x, 3, 1, 10), std::invalid_argument);
  EXPECT_THROW(discretise_equal_frequency(x, 1), std::invalid_argument);
  const std::vector<double> ok{1.0, 2.0, 3.0, 4.0};
  const DiscretisedFeatures f = discretise_features(ok, 4, 1, 2);
  const std::vector<double> short_target{1.0, 2.0};
  EXPECT_THROW(amifs_select(f, short_target), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
