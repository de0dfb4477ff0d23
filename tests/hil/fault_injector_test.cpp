// The fault injector: every submitted sample is released once or counted dropped,
// each fault does what it says inside its window only, and the seed fixes the faults.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "hil/fault_injector.hpp"

namespace fuzzyrl::hil {
namespace {

msg::Observation sample(std::uint64_t seq, double value) {
  msg::Observation o;
  o.seq(seq);
  o.n_values(4);
  for (std::size_t i = 0; i < 4; ++i) o.values()[i] = value + static_cast<double>(i);
  return o;
}

struct Released {
  std::uint64_t seq;
  double v0;
  unsigned events;
  bool duplicate;
};

std::vector<Released> run(FaultInjector& inj, int n, std::int64_t step_ns = 1'000'000) {
  std::vector<Released> out;
  auto cb = [&](const msg::Observation& o, unsigned ev, bool dup) { out.push_back({o.seq(), o.values()[0], ev, dup}); };
  for (int k = 0; k < n; ++k) {
    const std::int64_t now = k * step_ns;
    inj.submit(sample(static_cast<std::uint64_t>(k + 1), k), static_cast<std::uint64_t>(k), now);
    inj.release_due(now, cb);
  }
  inj.flush(cb);
  return out;
}

TEST(HilFaultInjector, NoFaultsReleasesEverySampleOnceInOrder) {
  FaultInjector inj(FaultConfig{});
  const auto out = run(inj, 50);
  ASSERT_EQ(out.size(), 50u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].seq, i + 1);
    EXPECT_EQ(out[i].events, 0u);
  }
  EXPECT_EQ(inj.counters().released, 50u);
  EXPECT_EQ(inj.counters().dropped, 0u);
}

TEST(HilFaultInjector, DropsAreCountedAndNothingElseIsLost) {
  FaultConfig c;
  c.drop.rate = 0.3;
  FaultInjector inj(c);
  const auto out = run(inj, 1000);
  const auto& k = inj.counters();
  EXPECT_GT(k.dropped, 200u);
  EXPECT_LT(k.dropped, 400u);
  EXPECT_EQ(k.submitted, 1000u);
  EXPECT_EQ(out.size() + k.dropped, 1000u);
  EXPECT_EQ(k.released, out.size());
}

TEST(HilFaultInjector, DuplicatesFollowTheOriginalAndAreCounted) {
  FaultConfig c;
  c.duplicate.rate = 0.5;
  FaultInjector inj(c);
  const auto out = run(inj, 200);
  const auto& k = inj.counters();
  EXPECT_GT(k.duplicated, 50u);
  EXPECT_EQ(out.size(), 200u + k.duplicated);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].duplicate) {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(out[i].seq, out[i - 1].seq);
      EXPECT_FALSE(out[i - 1].duplicate);
    }
  }
}

TEST(HilFaultInjector, ReorderedSamplesAreOvertakenByLaterOnes) {
  FaultConfig c;
  c.reorder.rate = 0.2;
  c.reorder_delay_s = 0.0025;  // 2.5 samples at 1 ms
  FaultInjector inj(c);
  const auto out = run(inj, 300);
  EXPECT_GT(inj.counters().reordered, 20u);
  int inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) inversions += out[i].seq < out[i - 1].seq ? 1 : 0;
  EXPECT_GT(inversions, 0);
  EXPECT_EQ(out.size(), 300u);
}

TEST(HilFaultInjector, DelayHoldsSamplesUntilDue) {
  FaultConfig c;
  c.delay_s = 0.010;
  FaultInjector inj(c);
  int released = 0;
  auto cb = [&](const msg::Observation&, unsigned, bool) { ++released; };
  inj.submit(sample(1, 0), 0, 0);
  inj.release_due(9'999'999, cb);
  EXPECT_EQ(released, 0);
  EXPECT_EQ(inj.next_release_ns(), 10'000'000);
  inj.release_due(10'000'000, cb);
  EXPECT_EQ(released, 1);
}

TEST(HilFaultInjector, StuckSensorRepeatsTheLastValuesOnlyInsideItsWindow) {
  FaultConfig c;
  c.stuck_enabled = true;
  c.stuck.from_step = 10;
  c.stuck.until_step = 20;
  FaultInjector inj(c);
  const auto out = run(inj, 30);
  ASSERT_EQ(out.size(), 30u);
  for (std::size_t k = 0; k < 30; ++k) {
    const bool inside = k >= 10 && k < 20;
    EXPECT_EQ(out[k].v0, inside ? 9.0 : static_cast<double>(k)) << k;
    EXPECT_EQ((out[k].events & kEventStuck) != 0, inside) << k;
  }
  EXPECT_EQ(inj.counters().stuck, 10u);
}

TEST(HilFaultInjector, NanReadingsInsideTheWindow) {
  FaultConfig c;
  c.nan.rate = 1.0;
  c.nan.from_step = 5;
  c.nan.until_step = 8;
  FaultInjector inj(c);
  const auto out = run(inj, 10);
  for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(std::isnan(out[k].v0), k >= 5 && k < 8) << k;
  EXPECT_EQ(inj.counters().nan, 3u);
}

TEST(HilFaultInjector, SameSeedSameFaultsOtherSeedOtherFaults) {
  FaultConfig c;
  c.drop.rate = 0.2;
  c.duplicate.rate = 0.2;
  c.jitter_s = 0.002;
  auto seqs = [](const FaultConfig& cfg) {
    FaultInjector inj(cfg);
    std::vector<std::uint64_t> s;
    for (const auto& r : run(inj, 300)) s.push_back(r.seq);
    return s;
  };
  const auto a = seqs(c);
  EXPECT_EQ(a, seqs(c));
  c.seed = 2;
  EXPECT_NE(a, seqs(c));
}

TEST(HilFaultInjector, RejectsBadConfigurationNamingTheField) {
  auto message = [](FaultConfig c) {
    try {
      FaultInjector inj(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FaultConfig c;
  c.drop.rate = 1.5;
  EXPECT_NE(message(c).find("faults.drop.rate"), std::string::npos);
  c = {};
  c.jitter_s = -1;
  EXPECT_NE(message(c).find("faults.jitter_s"), std::string::npos);
  c = {};
  c.delay_s = std::nan("");
  EXPECT_NE(message(c).find("faults.delay_s"), std::string::npos);
  c = {};
  c.nan.from_step = 10;
  c.nan.until_step = 5;
  EXPECT_NE(message(c).find("faults.nan"), std::string::npos);
}

TEST(HilFaultInjector, DescribesEvents) {
  EXPECT_EQ(describe_events(0), "");
  EXPECT_EQ(describe_events(kEventDropped | kEventNan), "dropped|nan");
}

}  // namespace
}  // namespace fuzzyrl::hil
