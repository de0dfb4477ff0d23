// The FPSRL driver on a synthetic fitness with a known optimum (imitating a smooth
// target controller), so it runs without a world model; plus feature-list files
// and data ranges.
#include "trainer/fpsrl/fpsrl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace fuzzyrl::trainer {
namespace {

std::vector<ValueRange> cartpole_ranges() { return {{-3.14, 3.14}, {-10.0, 10.0}, {-2.0, 2.0}, {-5.0, 5.0}}; }

// Fitness: minus the mean squared error (in units of the 30 N range) between the
// policy's force and 30 tanh(theta) over a fixed grid of states.
PolicyBatchFitness imitation_fitness() {
  return [](std::span<const policy::CompiledPolicy* const> policies, std::span<double> out) {
    for (std::size_t i = 0; i < policies.size(); ++i) {
      double sse = 0.0;
      int count = 0;
      for (int a = -10; a <= 10; ++a) {
        for (int b = -2; b <= 2; ++b) {
          const double state[4] = {0.3 * a, 2.0 * b, 0.1 * b, -0.5 * b};
          double force = 0.0;
          policies[i]->evaluate(state, std::span<double>(&force, 1));
          const double err = (force - 30.0 * std::tanh(state[0])) / 30.0;
          sse += err * err;
          ++count;
        }
      }
      out[i] = -sse / count;
    }
  };
}

TEST(FpsrlTest, SwarmTunesARuleBaseTowardsTheTarget) {
  const FlatEncoding enc(policy::cartpole_spec(), cartpole_layout(2), cartpole_ranges());
  PsoConfig pso;
  pso.particles = 40;
  pso.max_iterations = 80;
  pso.seed = 3;
  const FpsrlResult r = run_fpsrl(enc, policy::cartpole_spec(), imitation_fitness(), pso);
  EXPECT_EQ(r.search.evaluations, 40u * 80u);
  // The zero policy scores about -0.55; two Gaussian rules fit tanh closely.
  EXPECT_GT(r.fitness, -0.02);
  // The returned policy is the scored one: re-evaluating it gives the same fitness.
  const policy::CompiledPolicy best = policy::CompiledPolicy::compile(r.policy, policy::cartpole_spec());
  const policy::CompiledPolicy* p = &best;
  double again = 0.0;
  imitation_fitness()(std::span<const policy::CompiledPolicy* const>(&p, 1), std::span<double>(&again, 1));
  EXPECT_DOUBLE_EQ(again, r.fitness);
  EXPECT_EQ(policy::complexity(r.policy), 63);
  // Same seed, same policy.
  const FpsrlResult twice = run_fpsrl(enc, policy::cartpole_spec(), imitation_fitness(), pso);
  EXPECT_EQ(twice.search.best_position, r.search.best_position);
}

TEST(FpsrlTest, ObservedRangesMapLaggedInputsToTheirColumn) {
  plants::Dataset data;
  data.plant = "ib";
  data.columns = {"traj", "step", "v", "g", "h", "p", "c", "f"};
  data.rows = 2;
  data.values = {0, 0, 10, 20, 30, 40, 50, 60,  //
                 0, 1, 15, 25, 35, 40, 55, 61};
  const auto ranges = observed_input_ranges(data, policy::ib_spec());
  ASSERT_EQ(ranges.size(), 180u);
  const int v7 = policy::ib_spec().input_index("v@7");
  EXPECT_DOUBLE_EQ(ranges[static_cast<std::size_t>(v7)].low, 10.0);
  EXPECT_DOUBLE_EQ(ranges[static_cast<std::size_t>(v7)].high, 15.0);
  const int f29 = policy::ib_spec().input_index("f@29");
  EXPECT_DOUBLE_EQ(ranges[static_cast<std::size_t>(f29)].high, 61.0);
  data.columns[7] = "fatigue";
  EXPECT_THROW(observed_input_ranges(data, policy::ib_spec()), std::invalid_argument);
}

// One cell of 1e308 made the search's bounds so wide that FPSRL produced a policy that
// computed NaN; such a data set is now refused, naming the column and the row.
TEST(FpsrlTest, AValueNoPolicyCanBeCentredOnIsRefused) {
  plants::Dataset data;
  data.plant = "cartpole";
  data.columns = {"traj", "step", "theta", "theta_dot", "rho", "rho_dot"};
  data.rows = 2;
  data.values = {0, 0, 0.1, 0.2, 0.3, 0.4,  //
                 0, 1, 0.1, 1e308, 0.3, 0.4};
  try {
    observed_input_ranges(data, policy::cartpole_spec());
    FAIL() << "a data set holding 1e308 gave ranges";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("column 'theta_dot' holds 1e+308 in data row 2"), std::string::npos) << e.what();
  }
}

TEST(FpsrlTest, FeatureListsRoundTripAndBadFilesAreRefused) {
  const std::string dir = FUZZYRL_BINARY_DIR;
  const FeatureLists lists{"ib", {{"f@0", "v@7"}, {"c@0", "p"}, {"h@4", "h@10"}}};
  write_feature_lists(lists, dir + "/features_test.json");
  const FeatureLists back = read_feature_lists(dir + "/features_test.json");
  EXPECT_EQ(back.plant, "ib");
  EXPECT_EQ(back.per_action, lists.per_action);

  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  EXPECT_THROW(read_feature_lists(dir + "/missing.json"), std::runtime_error);
  EXPECT_THROW(read_feature_lists(write("f1.json", "{\"format\": \"x\"")), std::runtime_error);
  EXPECT_THROW(read_feature_lists(write("f2.json", R"({"format": "fuzzyrl.features", "format_version": 2,
      "plant": "ib", "features": {}})")), std::runtime_error);
  EXPECT_THROW(read_feature_lists(write("f3.json", R"({"format": "fuzzyrl.features", "format_version": 1,
      "plant": "ib", "features": {"delta_v": ["z@3"], "delta_g": [], "delta_h": []}})")), std::runtime_error);
  EXPECT_THROW(read_feature_lists(write("f4.json", R"({"format": "fuzzyrl.features", "format_version": 1,
      "plant": "ib", "features": {"delta_v": ["v@1"], "delta_g": []}})")), std::runtime_error);
}

// The model reader's bug tests/fuzz found (fuzz_world_model), here too: a number beyond
// the double range escaped as nlohmann's out_of_range instead of an error naming the file.
TEST(FpsrlTest, FeatureListsWithANumberBeyondTheDoubleRangeAreRefusedNamingTheFile) {
  try {
    parse_feature_lists(R"({"format": "fuzzyrl.features", "format_version": 1e999})", "f.json");
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("f.json: a number is out of the double range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fuzzyrl::trainer
