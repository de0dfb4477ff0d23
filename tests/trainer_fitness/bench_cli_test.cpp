// `fuzzyrl bench fitness --json` as a real process: which engine runs which model, the
// figures it reports, and its refusals. (What the figures are is measured, not tested.)
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace {

namespace test_support = fuzzyrl::test_support;
using Result = test_support::CommandResult;

Result run(const std::string& args) {
  return test_support::run_command(std::string(FUZZYRL_CLI) + " bench fitness " + args);
}

TEST(BenchFitnessCli, ReportsEveryFigureForEachEngine) {
  const std::string small = " --policies 3 --states 7 --horizon 12 --repeats 2 --json";
  const struct {
    std::string args;
    const char* engine;
  } cases[] = {{"--plant cartpole", "column"},
               {"--plant cartpole --layout separate --hidden 16,16 --threads 2", "column"},
               {"--plant ib --layout window", "column"},
               {"--plant ib --layout features", "column"}};
  for (const auto& c : cases) {
    const Result r = run(c.args + small);
    ASSERT_EQ(r.exit_code, 0) << c.args;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["engine"], c.engine) << c.args;
    EXPECT_EQ(j["policies"], 3);
    EXPECT_EQ(j["states"], 7);
    EXPECT_EQ(j["horizon"], 12);
    EXPECT_EQ(j["batch_seconds"].size(), 2U);
    // Random networks have no data support: every rollout runs the whole horizon.
    EXPECT_NEAR(j["model_steps_per_s"].get<double>() / j["evaluations_per_s"].get<double>(), 7 * 12, 1e-6) << c.args;
    for (const char* k : {"evaluations_per_s", "network_gflops", "kernel_gflops_best_of_5", "gemm_gflops_best_of_5",
                          "share_of_kernel", "share_of_gemm"}) {
      EXPECT_GT(j[k].get<double>(), 0.0) << c.args << " " << k;
    }
  }
}

// With a trained model (its data support absorbs rollouts that leave it): the steps
// counted are the steps taken, at most the full horizon of every rollout.
TEST(BenchFitnessCli, RunsATrainedModel) {
  const std::string dir = ::testing::TempDir() + "fuzzyrl_bench_cli_" + std::to_string(::getpid());
  const std::string csv = dir + "_cp.csv", model = dir + "_cp_model.json";
  const std::string cli = std::string(FUZZYRL_CLI);
  ASSERT_EQ(std::system((cli + " dataset --plant cartpole --out " + csv + " --trajectories 10 --steps 60 --threads 1 >/dev/null 2>&1").c_str()), 0);
  ASSERT_EQ(std::system((cli + " model train --plant cartpole --data " + csv + " --out " + model + " --epochs 2 --threads 1 >/dev/null 2>&1").c_str()), 0);
  const Result r = run("--plant cartpole --model " + model + " --policies 4 --states 9 --horizon 30 --repeats 1 --json");
  std::remove(csv.c_str());
  std::remove(model.c_str());
  ASSERT_EQ(r.exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], model);
  EXPECT_EQ(j["layout"], "trained");
  const double steps_per_eval = j["model_steps_per_s"].get<double>() / j["evaluations_per_s"].get<double>();
  EXPECT_GT(steps_per_eval, 0.0);
  EXPECT_LE(steps_per_eval, 9.0 * 30.0 + 1e-6);
}

TEST(BenchFitnessCli, RefusesBadOptionsWithUsageExit) {
  EXPECT_EQ(run("--plant mountaincar --json").exit_code, 2);
  EXPECT_EQ(run("--plant cartpole --layout window --json").exit_code, 2);
  EXPECT_EQ(run("--plant ib --layout joint --json").exit_code, 2);
  EXPECT_EQ(run("--plant cartpole --hidden 0,3 --json").exit_code, 2);
  EXPECT_EQ(run("--plant cartpole --model /nonexistent/model.json --json").exit_code, 2);
  EXPECT_NE(run("--plant cartpole --policies 0 --json").exit_code, 0);
}

}  // namespace
