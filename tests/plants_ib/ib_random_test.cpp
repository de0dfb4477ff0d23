// The IB random sources: numpy-compatible streams, the own generator's
// distributions, and the replay source's bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "plants/ib/ib_random.hpp"

namespace fuzzyrl::plants {
namespace {

// Values numpy's legacy RandomState prints for these seeds (well-known outputs of
// np.random.seed(s); np.random.rand() / randn()).
TEST(PlantsIbRandom, NumpyUniformMatchesKnownValues) {
  IbNumpyRandom rng(0);
  EXPECT_EQ(rng.uniform(), 0.5488135039273248);
  EXPECT_EQ(rng.uniform(), 0.7151893663724195);
  EXPECT_EQ(rng.uniform(), 0.6027633760716439);
  rng.seed_with(42);
  EXPECT_EQ(rng.uniform(), 0.3745401188473625);
}

TEST(PlantsIbRandom, NumpyGaussMatchesKnownValuesAndCaches) {
  IbNumpyRandom rng(0);
  EXPECT_EQ(rng.standard_normal(), 1.764052345967664);
  EXPECT_EQ(rng.standard_normal(), 0.4001572083672233);
  // Re-seeding clears the cache: the first value comes again.
  rng.standard_normal();
  rng.seed_with(0);
  EXPECT_EQ(rng.standard_normal(), 1.764052345967664);
  // N(m, sd) shares the cache with Z.
  EXPECT_EQ(rng.normal(2.4, 0.4), 2.4 + 0.4 * 0.4001572083672233);
}

TEST(PlantsIbRandom, NumpyRandIntStaysInRangeAndCoversIt) {
  IbNumpyRandom rng(7);
  std::set<int> seen;
  for (int i = 0; i < 20000; ++i) {
    const int x = rng.rand_int(1, 100);
    ASSERT_GE(x, 1);
    ASSERT_LT(x, 100);
    seen.insert(x);
  }
  EXPECT_EQ(seen.size(), 99u);
}

TEST(PlantsIbRandom, NumpyBernoulliExtremes) {
  IbNumpyRandom rng(3);
  int ones_low = 0;
  int ones_high = 0;
  for (int i = 0; i < 10000; ++i) {
    ones_low += rng.bernoulli(0.001);
    ones_high += rng.bernoulli(0.999);
  }
  EXPECT_LT(ones_low, 40);     // expected 10
  EXPECT_GT(ones_high, 9960);  // expected 9990
}

// Sample moments of the own generator, each within 5 standard errors.
TEST(PlantsIbRandom, FastGeneratorMoments) {
  IbFastRandom rng(123);
  constexpr int kN = 200000;
  double su = 0, se = 0, sz = 0, sz2 = 0;
  int ones = 0;
  for (int i = 0; i < kN; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    se += rng.exponential(0.1);
    const double z = rng.standard_normal();
    sz += z;
    sz2 += z * z;
    ones += rng.bernoulli(0.3);
  }
  EXPECT_NEAR(su / kN, 0.5, 5 * std::sqrt(1.0 / 12 / kN));
  EXPECT_NEAR(se / kN, 0.1, 5 * 0.1 / std::sqrt(kN));
  EXPECT_NEAR(sz / kN, 0.0, 5 / std::sqrt(kN));
  EXPECT_NEAR(sz2 / kN, 1.0, 5 * std::sqrt(2.0 / kN));
  EXPECT_NEAR(static_cast<double>(ones) / kN, 0.3, 5 * std::sqrt(0.21 / kN));
}

TEST(PlantsIbRandom, FastGeneratorIsDeterministicPerSeed) {
  IbFastRandom a(99);
  IbFastRandom b(99);
  IbFastRandom c(100);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs = differs || x != c.uniform();
  }
  EXPECT_TRUE(differs);
  std::set<int> seen;
  for (int i = 0; i < 20000; ++i) seen.insert(a.rand_int(1, 100));
  EXPECT_EQ(*seen.begin(), 1);
  EXPECT_EQ(*seen.rbegin(), 99);
  EXPECT_EQ(seen.size(), 99u);
}

TEST(PlantsIbRandom, ReplayHandsBackValuesAndCountsWhatIsLeft) {
  IbReplayRandom rng({{IbDrawKind::kRandInt, 42, 0},
                      {IbDrawKind::kUniform, 0.25, 0},
                      {IbDrawKind::kExponential, 0.07, 1},
                      {IbDrawKind::kNormal, 2.9, 1},
                      {IbDrawKind::kStdNormal, -0.5, 1}});
  EXPECT_EQ(rng.draws_left(), 5u);
  EXPECT_EQ(rng.rand_int(1, 100), 42);
  EXPECT_EQ(rng.uniform(), 0.25);
  EXPECT_EQ(rng.exponential(0.1), 0.07);
  EXPECT_EQ(rng.normal(2.4, 0.4), 2.9);  // recorded values are the outputs
  EXPECT_EQ(rng.draws_left(), 1u);
  EXPECT_THROW(rng.uniform(), IbReplayError);  // a Z is next
  EXPECT_EQ(rng.standard_normal(), -0.5);
  EXPECT_THROW(rng.standard_normal(), IbReplayError);  // empty
}

TEST(PlantsIbRandom, ReplayRejectsRandIntOutsideTheCallsRange) {
  IbReplayRandom rng({{IbDrawKind::kRandInt, 100, 0}});
  EXPECT_THROW(rng.rand_int(1, 100), IbReplayError);
}

}  // namespace
}  // namespace fuzzyrl::plants
