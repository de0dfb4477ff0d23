// The mountain car end to end as a user runs it, every step a real `fuzzyrl` process:
// a data set, a world model, an FPSRL policy on it, that policy on the real plant, and
// the harness running the shipped scenario with plant node and controller over real
// Fast DDS (domain 213). What could fail: the model missing the dynamics (the search
// then finds nothing that reaches the goal on the real plant), the harness losing
// samples or differing from the in-process rollout.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using fuzzyrl::test_support::run_command;
using fuzzyrl::test_support::TempDir;

const std::string kCli = FUZZYRL_CLI;

// The one JSON object a --json command prints on stdout.
nlohmann::json json_of(const fuzzyrl::test_support::CommandResult& r) { return nlohmann::json::parse(r.out); }

TEST(MountainCarCli, LearnsAPolicyOnAModelThatHoldsTheGoalOnTheRealPlant) {
  const TempDir dir("mountaincar_cli");
  const auto data = run_command(kCli + " dataset --plant mountaincar --seed 1 --out " + dir.file("data.csv"));
  ASSERT_EQ(data.exit_code, 0) << data.err;
  const auto model = run_command(kCli + " model train --plant mountaincar --data " + dir.file("data.csv") + " --out " +
                                 dir.file("model.json") + " --json");
  ASSERT_EQ(model.exit_code, 0) << model.err;
  // 2 rules, 50 x 40 = 2,000 evaluations (offline 10,000 reach the goal from every test start).
  const auto search = run_command(kCli + " fpsrl --plant mountaincar --model " + dir.file("model.json") +
                                  " --rules 2 --particles 50 --iterations 40 --seed 1 --out " + dir.file("policy.json") +
                                  " --json");
  ASSERT_EQ(search.exit_code, 0) << search.err;
  const auto s = json_of(search);
  EXPECT_EQ(s["complexity"].get<int>(), 43);  // 2 rules over 2 inputs, plus alpha
  EXPECT_LT(s["model_fitness"].get<double>(), 0.0);
  // Scored on the real plant from the registry's evaluation starts (the valley, at rest).
  const auto real = run_command(kCli + " evaluate --plant mountaincar --policy " + dir.file("policy.json") +
                                " --real --states test --json");
  ASSERT_EQ(real.exit_code, 0) << real.err;
  const auto r = json_of(real);
  EXPECT_EQ(r["horizon"].get<int>(), 200);
  EXPECT_EQ(r["gamma"].get<double>(), 0.99);
  EXPECT_GE(r["success_rate"].get<double>(), 0.5) << real.out;
  // The zero policy never gets out of the valley (penalty 86.6, the whole horizon): the
  // learned one is far better, start state by start state.
  EXPECT_LT(r["penalty"].get<double>(), 80.0) << real.out;
  {
    std::ofstream zero(dir.file("zero.json"));
    zero << R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "mountaincar", "version": 1,
               "rule_bases": [{"action": "force", "alpha": 1.0, "rules": [{"output": 0.0, "dims": []}]}]})";
  }
  const auto cmp = run_command(kCli + " compare " + dir.file("policy.json") + " " + dir.file("zero.json") +
                               " --real --states test --json");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  const auto c = json_of(cmp);
  EXPECT_GE(c["per_state"]["a_wins"].get<int>(), 50) << cmp.out;
  EXPECT_EQ(c["held"]["b_only"].get<int>(), 0) << cmp.out;
  EXPECT_TRUE(c["rows"][0]["start"].contains("position")) << cmp.out;
}

TEST(MountainCarCli, TheHarnessRunsTheScenarioInLockstepAndReachesTheGoal) {
  const TempDir dir("mountaincar_hil");
  const std::string scenario = std::string(FUZZYRL_SOURCE_DIR) + "/hil/scenarios/mountaincar_lockstep.toml";
  const auto run = run_command("FUZZYRL_DOMAIN=213 timeout 120 " + kCli + " hil run " + scenario + " --out " +
                               dir.file("run") + " --require-goal --no-plots --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = json_of(run);
  EXPECT_EQ(report["lockstep_check"]["identical"], true) << run.out;
  EXPECT_EQ(report["harness"]["lost"].get<int>(), 0) << run.out;
  EXPECT_EQ(report["harness"]["pass"], true) << run.out;
  EXPECT_EQ(report["success_rate"].get<double>(), 1.0) << run.out;
}

}  // namespace
