// `fuzzyrl model train`, `fuzzyrl model eval --json` and `fuzzyrl evaluate --json`
// on a tiny IB data set, and `fuzzyrl evaluate --per-state` on the cart-pole, run as
// real processes.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"
#include "tests/trainer_model/cli_process.hpp"

namespace {

namespace fs = std::filesystem;

using Result = fuzzyrl::testing::CliResult;

class IbModelCli : public fuzzyrl::testing::CliProcessTest {
 protected:
  IbModelCli() : CliProcessTest("ib_model_cli") {}

};

TEST_F(IbModelCli, TrainEvalAndEvaluateOnTinyData) {
  const std::string csv = path("ib.csv"), model = path("ib_model.json"), policy = path("policy.json");
  Result r = run("dataset --plant ib --out " + csv + " --seed 4 --trajectories 3 --steps 160 --per-setpoint 1 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("model train --plant ib --data " + csv + " --out " + model + " --seed 2 --epochs 3 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(model));

  r = run("model eval --model " + model + " --data " + csv + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["plant"], "ib");
  EXPECT_EQ(eval["open_loop_k"].get<int>(), 100);
  for (const char* q : {"c", "f", "reward"}) {
    ASSERT_TRUE(eval["quantities"].contains(q)) << q;
    for (const char* k : {"one_step_rmse", "open_loop_rmse", "open_loop_rmse_at_k"}) {
      EXPECT_TRUE(eval["quantities"][q][k].is_number()) << q << " " << k;
    }
  }

  r = run("policy random --plant ib --seed 3 --out " + policy);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& mode : {"--model " + model, std::string("--real")}) {
    r = run("evaluate --plant ib --policy " + policy + " " + mode + " --data " + csv +
            " --states test --n-states 5 --horizon 20 --threads 1 --json");
    ASSERT_EQ(r.exit_code, 0) << mode << ": " << r.err;
    const nlohmann::json e = nlohmann::json::parse(r.out);
    for (const char* k : {"fitness", "penalty", "success_rate", "states"}) EXPECT_TRUE(e.contains(k)) << mode << " " << k;
    EXPECT_EQ(e["states"].get<int>(), 5);
    EXPECT_DOUBLE_EQ(e["penalty"].get<double>(), -e["fitness"].get<double>());
    EXPECT_LT(e["fitness"].get<double>(), 0.0);  // IB rewards are -c - 3f < 0
  }

  // Live starts (the benchmark's reset at a setpoint) need no data set, and the
  // figure names them with their setpoint.
  for (const std::string& mode : {"--model " + model, std::string("--real")}) {
    r = run("evaluate --plant ib --policy " + policy + " " + mode +
            " --ib-starts live --ib-setpoint 70 --n-states 3 --horizon 5 --threads 1 --json");
    ASSERT_EQ(r.exit_code, 0) << mode << ": " << r.err;
    const nlohmann::json e = nlohmann::json::parse(r.out);
    EXPECT_EQ(e["state_set"]["ib_starts"], "live") << mode;
    EXPECT_EQ(e["state_set"]["ib_setpoint"].get<double>(), 70.0) << mode;
    EXPECT_LT(e["fitness"].get<double>(), 0.0) << mode;
  }
  r = run("evaluate --plant ib --policy " + policy + " --real --n-states 3 --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--ib-starts live"), std::string::npos) << r.err;  // without --data: says what else works
  r = run("evaluate --plant ib --policy " + policy + " --real --ib-starts live --ib-setpoint 101 --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--ib-setpoint"), std::string::npos) << r.err;

  // Bad input is refused with a message naming the problem.
  {
    std::ofstream cut(path("cut.json"));
    const std::string text = fuzzyrl::test_support::read_file(model);
    cut << text.substr(0, text.size() / 2);
  }
  r = run("model eval --model " + path("cut.json") + " --data " + csv + " --json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  r = run("evaluate --plant cartpole --policy " + policy + " --model " + model + " --json");
  EXPECT_NE(r.exit_code, 0);
}

// The same process fixture for `fuzzyrl evaluate` on the cart-pole.
using EvaluateCli = IbModelCli;

// Without --states the real check scores on the test states, as fpsrl's and fgprl's
// real_fitness does, and the text names the set.
TEST_F(EvaluateCli, TheDefaultStatesAreTheTestStatesAndTheFigureNamesThem) {
  const std::string policy = path("cp_policy.json");
  Result r = run("policy random --plant cartpole --seed 5 --out " + policy);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("evaluate --plant cartpole --policy " + policy + " --real --n-states 3 --horizon 10 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("test states (3, seed 1)"), std::string::npos) << r.out;
  r = run("evaluate --plant cartpole --policy " + policy + " --real --states train --n-states 3 --horizon 10 "
          "--threads 1 --seed 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["state_set"], (nlohmann::json{{"set", "train"}, {"count", 3}, {"seed", 4}}));
}

TEST_F(EvaluateCli, PerStateRowsAddUpToTheFitness) {
  const std::string policy = path("cp_policy.json"), rows = path("per_state.csv");
  Result r = run("policy random --plant cartpole --seed 5 --out " + policy);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("evaluate --plant cartpole --policy " + policy +
          " --real --states test --n-states 6 --horizon 40 --threads 1 --json --per-state " + rows);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json e = nlohmann::json::parse(r.out);
  EXPECT_EQ(e["state_set"], (nlohmann::json{{"set", "test"}, {"count", 6}, {"seed", 1}}));
  std::ifstream in(rows);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "state,theta,theta_dot,rho,rho_dot,return,held");
  double sum = 0, held = 0;
  int n = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 7U) << line;
    EXPECT_EQ(v[0], n);
    EXPECT_GE(v[1], -3.1416);  // theta ~ U[-pi, pi], at rest
    EXPECT_LE(v[1], 3.1416);
    EXPECT_EQ(v[2], 0.0);
    sum += v[5];
    held += v[6];
    ++n;
  }
  EXPECT_EQ(n, 6);
  EXPECT_NEAR(sum / n, e["fitness"].get<double>(), 1e-6);
  EXPECT_NEAR(held / n, e["success_rate"].get<double>(), 1e-12);
  // An unwritable file is refused, naming the option.
  r = run("evaluate --plant cartpole --policy " + policy + " --real --n-states 2 --horizon 5 --per-state " +
          path("no/such/dir/x.csv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--per-state"), std::string::npos) << r.err;
}

}  // namespace
