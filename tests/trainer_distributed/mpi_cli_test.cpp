// The searches over real mpirun jobs of 1, 2 and 3 ranks (oversubscribed on this
// machine): the same seed writes the same files byte for byte and reports the same
// figures whatever the rank count; a rank that hangs or dies ends the job within a
// bounded time, naming the rank; an input error under mpirun ends it at once.
// Every process is bounded by `timeout`; MPI traffic stays on this host (shared memory
// between ranks, the launcher's own channel on the loopback interface).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

using Result = fuzzyrl::test_support::CommandResult;
using fuzzyrl::test_support::read_file;

class MpiCli : public ::testing::Test {
 protected:
  static fs::path dir() { return fs::temp_directory_path() / ("fuzzyrl_mpi_cli_" + std::to_string(::getpid())); }

  // `env` (VAR=value ...) then mpirun -np `ranks` fuzzyrl `args`, at most `limit_s`.
  static Result run(int ranks, const std::string& args, const std::string& env = "", int limit_s = 120) {
    return fuzzyrl::test_support::run_command(
        "cd " + dir().string() +
        " && env OMPI_MCA_btl=self,vader OMPI_MCA_oob_tcp_if_include=lo "
        "OMPI_MCA_btl_vader_single_copy_mechanism=none " + env + " timeout -k 5 " + std::to_string(limit_s) + " " +
        FUZZYRL_MPIEXEC + " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " " + FUZZYRL_CLI +
        " " + args);
  }

  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    // A small data set and model: the searches below take about a second each.
    const std::string cli = FUZZYRL_CLI;
    const std::string prep = "cd " + dir().string() + " && " + cli +
                             " dataset --plant cartpole --out cp.csv --seed 1 --trajectories 20 --steps 100 >/dev/null 2>&1 && " +
                             cli + " model train --plant cartpole --data cp.csv --out cp_model.json --seed 1 --epochs 5 "
                             "--hidden 16,16 >/dev/null 2>&1";
    ASSERT_EQ(std::system(prep.c_str()), 0) << prep;
    const std::string prep_ib = "cd " + dir().string() + " && " + cli +
                                " dataset --plant ib --out ib.csv --seed 1 --trajectories 4 --steps 100 --per-setpoint 1 "
                                ">/dev/null 2>&1 && " + cli +
                                " model train --plant ib --data ib.csv --out ib_model.json --seed 1 --epochs 2 "
                                "--hidden 8,8 >/dev/null 2>&1";
    ASSERT_EQ(std::system(prep_ib.c_str()), 0) << prep_ib;
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }

  // Runs the command on 1, 2 and 3 ranks, each writing under dir()/run, and moves the
  // folder to dir()/run<N> (the same paths inside every run's files).
  static std::vector<nlohmann::json> on_1_2_3_ranks(const std::string& args) {
    std::vector<nlohmann::json> summaries;
    for (int n = 1; n <= 3; ++n) {
      fs::remove_all(dir() / "run");
      fs::remove_all(dir() / ("run" + std::to_string(n)));
      fs::create_directories(dir() / "run");
      const Result r = run(n, args + " --json");
      EXPECT_EQ(r.exit_code, 0) << n << " ranks: " << r.err;
      if (r.exit_code != 0) return {};
      summaries.push_back(nlohmann::json::parse(r.out));
      fs::rename(dir() / "run", dir() / ("run" + std::to_string(n)));
    }
    return summaries;
  }

  static void expect_same_file(const std::string& rel) {
    const std::string one = read_file(dir() / "run1" / rel);
    ASSERT_FALSE(one.empty()) << rel;
    EXPECT_EQ(one, read_file(dir() / "run2" / rel)) << rel << ": 1 rank against 2";
    EXPECT_EQ(one, read_file(dir() / "run3" / rel)) << rel << ": 1 rank against 3";
  }

  static void expect_rank_figures(const std::vector<nlohmann::json>& s) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const int n = static_cast<int>(i) + 1;
      EXPECT_EQ(s[i]["ranks"], n);
      ASSERT_EQ(s[i]["busy_s"].size(), static_cast<std::size_t>(n));
      const double e = s[i]["efficiency"].get<double>();
      EXPECT_GT(e, 0.0);
      EXPECT_LE(e, 1.0 + 1e-9);
      if (n > 1) {
        EXPECT_GT(s[i]["scale_out"]["bytes_out"].get<double>(), 0.0);
        EXPECT_GT(s[i]["scale_out"]["bytes_in"].get<double>(), 0.0);
      }
    }
  }
};

TEST_F(MpiCli, FpsrlWritesTheSamePolicyOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "fpsrl --plant cartpole --model cp_model.json --rules 2 --particles 20 --iterations 6 --n-states 20 "
      "--threads 1 --seed 3 --out run/policy.json");
  ASSERT_EQ(s.size(), 3U);
  expect_same_file("policy.json");
  for (const char* k : {"model_fitness", "real_fitness", "evaluations", "pruned_evaluations", "iterations"}) {
    EXPECT_EQ(s[0][k], s[1][k]) << k;
    EXPECT_EQ(s[0][k], s[2][k]) << k;
  }
  EXPECT_GT(s[0]["pruned_evaluations"].get<int>(), 0) << "the floors were in play";
  // Each figure names its start states: the search's training set, the real check's test set.
  EXPECT_EQ(s[0]["model_states"], (nlohmann::json{{"set", "train"}, {"count", 20}, {"seed", 1}}));
  EXPECT_EQ(s[0]["real_states"], (nlohmann::json{{"set", "test"}, {"count", 20}, {"seed", 1}}));
  expect_rank_figures(s);
}

// CMA-ES behind the same seam: the same policy on any number of ranks, its floors in play.
TEST_F(MpiCli, FpsrlWithCmaesWritesTheSamePolicyOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "fpsrl --plant cartpole --model cp_model.json --rules 2 --optimizer cmaes --evaluations 150 --n-states 20 "
      "--threads 1 --seed 3 --out run/policy.json");
  ASSERT_EQ(s.size(), 3U);
  expect_same_file("policy.json");
  EXPECT_EQ(s[0]["optimizer"], "cmaes");
  for (const char* k : {"model_fitness", "real_fitness", "evaluations", "pruned_evaluations", "iterations"}) {
    EXPECT_EQ(s[0][k], s[1][k]) << k;
    EXPECT_EQ(s[0][k], s[2][k]) << k;
  }
  EXPECT_GT(s[0]["pruned_evaluations"].get<int>(), 0) << "the floors were in play";
  expect_rank_figures(s);
}

// The IB's start states come from the data set, which rank 0 sends the workers.
TEST_F(MpiCli, FpsrlOnTheIbWritesTheSamePolicyOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "fpsrl --plant ib --model ib_model.json --data ib.csv --rules 2 --inputs v@0,g@0,h@0 --particles 8 "
      "--iterations 3 --n-states 6 --threads 1 --seed 4 --out run/policy.json");
  ASSERT_EQ(s.size(), 3U);
  expect_same_file("policy.json");
  for (const char* k : {"model_fitness", "real_fitness", "evaluations"}) {
    EXPECT_EQ(s[0][k], s[1][k]) << k;
    EXPECT_EQ(s[0][k], s[2][k]) << k;
  }
  EXPECT_GT(s[1]["scale_out"]["bytes_out"].get<double>(), 100000.0) << "the data set's rows went to the worker";
  expect_rank_figures(s);
}

TEST_F(MpiCli, FgprlWritesTheSameFrontAndMembersOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "fgprl --plant cartpole --model cp_model.json --population 16 --generations 3 --n-states 10 "
      "--tune-particles 6 --tune-iterations 2 --threads 1 --seed 5 --out run/front.json --policy-dir run/members");
  ASSERT_EQ(s.size(), 3U);
  expect_same_file("front.json");
  ASSERT_FALSE(s[0]["members"].empty());
  for (const auto& m : s[0]["members"]) expect_same_file("members/c" + std::to_string(m["complexity"].get<int>()) + ".json");
  EXPECT_EQ(s[0]["model_states"]["set"], "train");
  EXPECT_EQ(s[0]["real_states"]["set"], "test");
  EXPECT_EQ(s[0]["real_states"]["count"], 10);
  for (const char* k : {"members", "evaluations", "tune_evaluations", "best_model_fitness", "best_real_fitness"}) {
    EXPECT_EQ(s[0][k], s[1][k]) << k;
    EXPECT_EQ(s[0][k], s[2][k]) << k;
  }
  expect_rank_figures(s);
}

// `fuzzyrl paper` runs its searches in its own process, so under mpirun they spread
// over the ranks like the commands they stand for.
TEST_F(MpiCli, PaperWritesTheSameSearchesAndReportOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "paper --plant cartpole --data cp.csv --epochs 5 --runs 1 --budget 100 --structures 2 --particles 10 "
      "--population 10 --tune-evaluations 20 --n-states 10 --threads 1 --out run/paper");
  ASSERT_EQ(s.size(), 3U);
  expect_same_file("paper/fpsrl/rules2/run1.json");
  expect_same_file("paper/fgprl/run1.front.json");
  // The figures (the reports' timings differ).
  for (int n = 1; n <= 2; ++n) {
    EXPECT_EQ(s[0]["searches_done"], s[n]["searches_done"]);
    EXPECT_EQ(s[0]["fpsrl"][0]["model_penalty"], s[n]["fpsrl"][0]["model_penalty"]);
    EXPECT_EQ(s[0]["fpsrl"][0]["real_penalty"], s[n]["fpsrl"][0]["real_penalty"]);
    EXPECT_EQ(s[0]["fgprl"]["median_front"], s[n]["fgprl"]["median_front"]);
    EXPECT_EQ(s[0]["fgprl"]["best_at_or_below"], s[n]["fgprl"]["best_at_or_below"]);
  }
  for (int n = 1; n <= 3; ++n) {
    const auto summary =
        nlohmann::json::parse(read_file(dir() / ("run" + std::to_string(n)) / "paper/fpsrl/rules2/run1.summary.json"));
    EXPECT_EQ(summary["ranks"], n);
  }
}

TEST_F(MpiCli, TheTrainersOfflineSearchPublishesTheSameVersionsOnOneTwoAndThreeRanks) {
  const auto s = on_1_2_3_ranks(
      "trainer run --plant cartpole --offline --data cp.csv --rounds 2 --iterations 3 --particles 10 --states 10 "
      "--horizon 100 --model-epochs 5 --threads 1 --rules 2 --seed 2 --run-dir run");
  ASSERT_EQ(s.size(), 3U);
  ASSERT_GE(s[0]["published"].size(), 1U);
  for (const auto& p : fs::directory_iterator(dir() / "run1" / "policies")) {
    const std::string name = p.path().filename().string();
    if (name.find("provenance") != std::string::npos) continue;  // it holds the publishing time
    expect_same_file("policies/" + name);
  }
  for (const char* k : {"best_model_fitness", "evaluations", "pruned_evaluations", "rounds"}) {
    EXPECT_EQ(s[0][k], s[1][k]) << k;
    EXPECT_EQ(s[0][k], s[2][k]) << k;
  }
  expect_rank_figures(s);
}

TEST_F(MpiCli, AHungRankEndsTheJobWithinTheBoundNamingIt) {
  const Result r = run(3,
                       "fpsrl --plant cartpole --model cp_model.json --rules 2 --particles 20 --iterations 5 "
                       "--n-states 20 --threads 1 --out hung.json",
                       "FUZZYRL_MPI_FAULT=hang:2 FUZZYRL_RANK_TIMEOUT=2", 60);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 124) << "the job had to be killed by timeout: it hung";
  EXPECT_NE(r.err.find("MPI rank 2 did not answer within 2 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir() / "hung.json"));
}

TEST_F(MpiCli, ADeadRankEndsTheJobNamingIt) {
  const Result r = run(3,
                       "fpsrl --plant cartpole --model cp_model.json --rules 2 --particles 20 --iterations 5 "
                       "--n-states 20 --threads 1 --out dead.json",
                       "FUZZYRL_MPI_FAULT=exit:1", 60);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 124) << "the job had to be killed by timeout: it hung";
  // mpirun names the process as [[job,step],rank].
  EXPECT_TRUE(std::regex_search(r.err, std::regex(R"(\[\[[0-9]+,[0-9]+\],1\])"))) << r.err;
  EXPECT_FALSE(fs::exists(dir() / "dead.json"));
}

TEST_F(MpiCli, AnInputErrorEndsEveryRankAtOnce) {
  const Result r = run(2, "fpsrl --plant cartpole --model missing.json --rules 2 --out x.json", "", 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--model"), std::string::npos) << r.err;
  const Result ok = run(2, "version", "", 60);
  EXPECT_EQ(ok.exit_code, 0) << ok.err << " (a command without a search: the worker rank is told to stop)";
}

}  // namespace
