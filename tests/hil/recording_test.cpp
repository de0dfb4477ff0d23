// Recording CSV round trip, the reference rollout, step comparison and the recording
// analysis that finds HOLD reactions.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hil/episodes.hpp"
#include "hil/recorder.hpp"
#include "hil/rollout.hpp"
#include "hil/runner.hpp"
#include "rt_controller/policy/random_policy.hpp"

namespace fuzzyrl::hil {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "hil_" + std::to_string(getpid()) + "_" + name;
}

TEST(HilRecording, StepRowsRoundTripBitExact) {
  const std::string path = temp_path("rt.csv");
  const std::vector<double> obs{0.1, 1.0 / 3.0, -2.5e-300, 3.141592653589793};
  const std::vector<double> act{-29.999999999999996};
  {
    Recorder r(path, {"theta", "theta_dot", "rho", "rho_dot"}, {"force"});
    RecordRow row;
    row.kind = "obs";
    row.obs = obs;
    r.write(row);
    row.kind = "step";
    row.episode = 1;
    row.step = 4;
    row.reward = -1;
    row.action = act;
    r.write(row);
    EXPECT_EQ(r.rows(), 2u);
  }
  const auto steps = read_recorded_steps(path, 4, 1);
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].episode, 1u);
  EXPECT_EQ(steps[0].step, 4u);
  EXPECT_EQ(steps[0].obs, obs);
  EXPECT_EQ(steps[0].action, act);
  EXPECT_EQ(steps[0].reward, -1.0);
  std::remove(path.c_str());
}

TEST(HilRecording, MalformedStepRowNamesTheLine) {
  const std::string path = temp_path("bad.csv");
  {
    std::ofstream out(path);
    out << "header\nstep,0,1,2,0,0,,0,x,0,0,0,0,1,2,3,4,5\n";
  }
  try {
    read_recorded_steps(path, 4, 1);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(HilRollout, ReferenceRolloutIsDeterministicAndComparisonFindsADifference) {
  RolloutSpec spec;
  spec.plant.name = "cartpole";
  spec.seed = 3;
  spec.steps = 40;
  spec.episodes = 2;
  spec.start_states = {{3.0, 0.0, 0.0, 0.0}};
  const auto policy = policy::random_policy(policy::cartpole_spec(), 5);
  const auto a = reference_rollout(spec, policy);
  const auto b = reference_rollout(spec, policy);
  ASSERT_EQ(a.size(), 80u);
  const auto same = compare_steps(a, b);
  EXPECT_TRUE(same.identical);
  EXPECT_EQ(same.compared, 80u);
  auto c = b;
  c[57].obs[1] = std::nextafter(c[57].obs[1], 1e9);
  const auto diff = compare_steps(a, c);
  EXPECT_FALSE(diff.identical);
  EXPECT_NE(diff.first_difference.find("episode 1 step 18 obs[1]"), std::string::npos) << diff.first_difference;
  c.pop_back();
  EXPECT_FALSE(compare_steps(a, c).identical);
}

TEST(HilRollout, IbRolloutUsesTheLaggedWindowAndEpisodeSeeds) {
  RolloutSpec spec;
  spec.plant.name = "ib";
  spec.steps = 50;
  spec.episodes = 2;
  policy::RandomPolicyOptions o;
  o.inputs = {"v@0", "c@13", "f@29", "h@3"};
  o.center_low = 0;
  o.center_high = 100;
  o.sigma_low = 10;
  o.sigma_high = 50;
  const auto policy = policy::random_policy(policy::ib_spec(), 8, o);
  const auto a = reference_rollout(spec, policy);
  ASSERT_EQ(a.size(), 100u);
  // The two episodes start from different seeds, so they differ.
  bool differ = false;
  for (std::size_t k = 0; k < 50; ++k) differ |= a[k].obs != a[50 + k].obs;
  EXPECT_TRUE(differ);
  EXPECT_NE(episode_seed(1, 0), episode_seed(1, 1));
  EXPECT_NE(episode_seed(1, 0), episode_seed(2, 0));
}

TEST(HilEpisodes, ParseStateNamesTheBadEntry) {
  EXPECT_EQ(parse_state("1,2.5,-3"), (std::vector<double>{1, 2.5, -3}));
  try {
    parse_state("1,x,3");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("entry 1 'x'"), std::string::npos);
  }
  EXPECT_THROW(parse_state("1,nan"), std::invalid_argument);
  EXPECT_THROW(parse_state(""), std::invalid_argument);
}

TEST(HilAnalysis, FindsHoldAfterTheFaultAndRecoveryAfterIt) {
  const std::string path = temp_path("an.csv");
  {
    Recorder r(path, {"a"}, {"f"});
    auto row = [&](const char* kind, std::int64_t t, const char* ev, int hold, int copy = 0) {
      RecordRow x;
      x.kind = kind;
      x.stamp_ns = t;
      x.events = ev;
      x.hold = hold;
      x.copy = copy;
      r.write(x);
    };
    row("obs", 1'000'000, "", 0);
    row("act", 1'100'000, "", 0);
    row("obs", 2'000'000, "nan", 0);
    row("drop", 2'500'000, "dropped", 0);
    row("obs", 3'000'000, "nan", 0);
    row("act", 12'000'000, "", 1);  // HOLD 10 ms after the first NaN
    row("obs", 13'000'000, "", 0);
    row("obs", 13'000'000, "duplicated", 0, 1);
    row("act", 14'000'000, "", 0);  // recovered
  }
  const auto j = analyse_recording(path, 0.001, 10);
  EXPECT_EQ(j["rows"]["obs"], 5);
  EXPECT_EQ(j["rows"]["obs_copies"], 1);
  EXPECT_EQ(j["rows"]["drop"], 1);
  EXPECT_EQ(j["rows"]["hold_actions"], 1);
  const auto& nan = j["sample_faults"]["nan"];
  EXPECT_EQ(nan["samples"], 2);
  EXPECT_DOUBLE_EQ(nan["hold_after_ms"].get<double>(), 10.0);
  EXPECT_NEAR(nan["hold_after_periods"].get<double>(), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(nan["recovered_after_ms"].get<double>(), 11.0);
  EXPECT_EQ(j["sample_faults"]["dropped"]["samples"], 1);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace fuzzyrl::hil

namespace fuzzyrl::hil {
namespace {

// The policy runtime's physical ranges (exports, rule text) are the plants' own.
TEST(HilPlants, PolicySpecRangesAreThePlantsObservationRanges) {
  for (const char* name : {"cartpole", "ib"}) {
    SCOPED_TRACE(name);
    PlantChoice choice;
    choice.name = name;
    const auto plant = make_hil_plant(choice);
    const policy::PlantSpec& spec = *policy::find_plant_spec(name);
    const auto& ranges = plant->observation_ranges();
    ASSERT_EQ(spec.value_ranges.size(), ranges.size());
    for (std::size_t j = 0; j < ranges.size(); ++j) {
      EXPECT_EQ(spec.value_ranges[j].low, ranges[j].low) << j;
      EXPECT_EQ(spec.value_ranges[j].high, ranges[j].high) << j;
    }
    EXPECT_EQ(spec.input_range(static_cast<int>(spec.inputs.size()) - 1).high, ranges.back().high) << "lags share it";
  }
}

}  // namespace
}  // namespace fuzzyrl::hil
