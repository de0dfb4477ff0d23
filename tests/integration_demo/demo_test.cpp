// `fuzzyrl demo --quick`: plant node, controller and trainer as real processes over
// real Fast DDS on this test's own domain. Asserts that at least one swap happened,
// that the live penalty after the last swap is lower than under the exploration
// policy, and the trainer's run folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `fuzzyrl demo <args> --json` on DDS domain `domain` in a fresh folder `dir`
// (the run folder is dir/run) and returns its exit code and stderr; the report is
// dir/out.json.
struct DemoRun {
  int rc = -1;
  std::string err;
};
DemoRun run_demo(const fs::path& dir, int domain, const std::string& args) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = "FUZZYRL_DOMAIN=" + std::to_string(domain) + " " + FUZZYRL_CLI + " demo " + args +
                          " --json --run-dir '" + (dir / "run").string() + "' > '" + (dir / "out.json").string() +
                          "' 2> '" + (dir / "err.txt").string() + "'";
  DemoRun r;
  r.rc = std::system(cmd.c_str());
  r.err = slurp(dir / "err.txt");
  return r;
}

// What every plant's quick demo must show: it ran, swapped in a learned version, and the
// final version did better live than the exploration it learned from (mean penalty
// over the complete episodes each ran).
void expect_learned_beats_exploration(const nlohmann::json& report) {
  ASSERT_TRUE(report.is_object());
  EXPECT_TRUE(report["ok"].get<bool>()) << report.dump(2);
  EXPECT_GE(report["swaps"].get<int>(), 1) << report.dump(2);
  ASSERT_TRUE(report["exploration_penalty"].is_number()) << report.dump(2);
  ASSERT_TRUE(report["final_penalty"].is_number()) << report.dump(2);
  EXPECT_LT(report["final_penalty"].get<double>(), report["exploration_penalty"].get<double>()) << report.dump(2);
}

// The quick demo's final policy must be better live than the exploration policy it
// learned from: mean penalty (steps outside the goal per 200-step episode) over the
// complete episodes each ran. Exploration almost never reaches the goal (~197.6); the
// quick plan's final policies measured 150.6 and 155.6 (docs/notes/node.md).
TEST(IntegrationDemo, QuickDemoSwapsInABetterPolicyLive) {
  const fs::path dir = fs::temp_directory_path() / ("fuzzyrl_demo_test_" + std::to_string(::getpid()));
  // --extra-swarm fresh: the extra rounds (if any) run a swarm of their own, checked
  // in the trainer's events below (the plan's default continues the planned one).
  const DemoRun run = run_demo(dir, 210, "--quick --extra-swarm fresh");
  ASSERT_EQ(run.rc, 0) << run.err;
  const auto report = nlohmann::json::parse(slurp(dir / "out.json"));
  expect_learned_beats_exploration(report);
  if (::testing::Test::HasFatalFailure()) return;
  // The final policy on the real plant from the 100 test states (paper protocol): it
  // reaches the goal from some of them (never reaching it costs the whole discounted
  // horizon, (1 - 0.994^500) / 0.006 = 158.5).
  const auto& real = report["final_real_test"];
  ASSERT_TRUE(real.is_object() && real.contains("penalty")) << report.dump(2);
  EXPECT_EQ(real["states"].get<int>(), 100);
  EXPECT_EQ(real["version"], report["final_version"]);
  EXPECT_GT(real["penalty"].get<double>(), 0.0);
  EXPECT_LT(real["penalty"].get<double>(), 158.0) << real.dump();
  EXPECT_GT(real["success_rate"].get<double>(), 0.0) << real.dump();

  // The quick plan searches on after its 4 planned rounds until the active version
  // held the goal in 2 live episodes in a row, within 60 s of search. Reached: the plant's
  // recording shows that version holding the goal too. Not reached: the search used its
  // time.
  const auto& goal = report["trainer"]["live_goal"];
  ASSERT_TRUE(goal.is_object()) << report.dump(2);
  EXPECT_EQ(goal["episodes"].get<int>(), 2);
  EXPECT_EQ(report["trainer"]["rounds"].get<int>(), 4 + goal["extra_rounds"].get<int>());
  // The search stopped rollouts that could not beat their particle's best, over all the
  // models the rounds retrained (the count survives the engines' replacement).
  EXPECT_GT(report["trainer"]["pruned_evaluations"].get<std::uint64_t>(), 0u) << report.dump(2);
  EXPECT_LT(report["trainer"]["pruned_evaluations"].get<std::uint64_t>(), report["trainer"]["evaluations"].get<std::uint64_t>());
  // A streak running when the search time is up is watched to its end: met then only
  // after the full search time.
  ASSERT_TRUE(goal["met_after_search_time"].is_boolean()) << goal.dump();
  if (goal["met_after_search_time"].get<bool>()) {
    EXPECT_TRUE(goal["met"].get<bool>()) << goal.dump();
    EXPECT_GE(report["trainer"]["search_seconds"].get<double>(), 59.0) << report.dump(2);
  }
  if (goal["met"].get<bool>()) {
    EXPECT_GE(goal["streak"].get<int>(), 2);
    bool seen = false;
    for (const auto& v : report["versions"]) {
      if (v["version"] != goal["version"]) continue;
      seen = true;
      EXPECT_GE(v["episodes"].get<int>(), 2) << v.dump();
      EXPECT_GE(v["success_rate"].get<double>() * v["episodes"].get<double>(), 2.0 - 1e-9) << v.dump();
    }
    EXPECT_TRUE(seen) << report.dump(2);
  } else {
    EXPECT_LT(goal["streak"].get<int>(), 2);
    EXPECT_GE(report["trainer"]["search_seconds"].get<double>(), 59.0) << report.dump(2);
  }

  // The run folder: data, model, every published policy with its provenance.
  const fs::path t = dir / "run" / "trainer";
  // The planned rounds continue lineage 0; the extra rounds are lineage 1's, a fresh swarm.
  {
    std::ifstream events(t / "events.jsonl");
    int searches = 0;
    for (std::string line; std::getline(events, line);) {
      const auto e = nlohmann::json::parse(line);
      if (e["event"] != "search") continue;
      ++searches;
      EXPECT_EQ(e["lineage"].get<int>(), e["round"].get<int>() < 4 ? 0 : 1) << line;
    }
    EXPECT_EQ(searches, report["trainer"]["rounds"].get<int>());
  }
  EXPECT_TRUE(fs::exists(t / "data.csv"));
  EXPECT_TRUE(fs::exists(t / "model.json"));
  EXPECT_TRUE(fs::exists(t / "trainer.log"));
  const auto final_version = report["final_version"].get<std::uint64_t>();
  const fs::path prov = t / "policies" / ("v" + std::to_string(final_version) + ".provenance.json");
  ASSERT_TRUE(fs::exists(prov));
  const auto p = nlohmann::json::parse(slurp(prov));
  EXPECT_EQ(p["outcome"], "live");
  EXPECT_EQ(p["method"], "fpsrl");
  // Shadow promotion is the demo's default: every learned version ran beside the active
  // one first (the exploration policy acts first, so the final version had one to run
  // beside); one that acted passed its shadow run, one that failed never acted.
  ASSERT_TRUE(p.contains("shadow")) << p.dump(2);
  EXPECT_EQ(p["shadow"]["verdict"], "passed") << p.dump(2);
  EXPECT_GE(p["shadow"]["cycles"].get<std::uint64_t>(), report["shadow"]["min_cycles"].get<std::uint64_t>());
  EXPECT_EQ(p["shadow"]["nonfinite"], 0);
  ASSERT_TRUE(report["shadow"]["enabled"].get<bool>());
  ASSERT_FALSE(report["shadow"]["runs"].empty()) << report.dump(2);
  for (const auto& r : report["shadow"]["runs"]) {
    const bool passed = r["verdict"] == "passed";
    const std::string outcome = r["outcome"].get<std::string>();
    if (!passed) {
      EXPECT_EQ(outcome.rfind("shadow failed", 0), 0u) << r.dump();
    }
    for (const auto& v : report["versions"]) {
      if (v["version"] == r["version"] && !passed) ADD_FAILURE() << "a failed shadow ran episodes: " << v.dump();
    }
  }
  for (const char* field : {"data", "model", "seed", "evaluations", "model_fitness"}) EXPECT_TRUE(p.contains(field)) << field;
  // The data set has the columns of `fuzzyrl dataset`.
  std::ifstream data(t / "data.csv");
  std::string header;
  std::getline(data, header);
  EXPECT_EQ(header, "traj,step,theta,theta_dot,rho,rho_dot,force,next_theta,next_theta_dot,next_rho,next_rho_dot,reward");
  // `runs list` reads the demo's folder back as a demo run with its final figure, and
  // the trainer's folder inside it as a trainer run.
  const std::string list_cmd = std::string(FUZZYRL_CLI) + " runs list --json '" + dir.string() + "' > '" +
                               (dir / "list.json").string() + "'";
  ASSERT_EQ(std::system(list_cmd.c_str()), 0);
  const auto listed = nlohmann::json::parse(slurp(dir / "list.json"));
  ASSERT_EQ(listed["runs"].size(), 1U) << listed.dump(2);
  EXPECT_EQ(listed["runs"][0]["kind"], "demo");
  EXPECT_EQ(listed["runs"][0]["plant"], "cartpole");
  EXPECT_NE(listed["runs"][0]["headline"].get<std::string>().find("final v" + std::to_string(report["final_version"].get<int>())),
            std::string::npos)
      << listed.dump(2);
  const std::string inner_cmd = std::string(FUZZYRL_CLI) + " runs list --json '" + (dir / "run").string() + "' > '" +
                                (dir / "inner.json").string() + "'";
  ASSERT_EQ(std::system(inner_cmd.c_str()), 0);
  const auto inner = nlohmann::json::parse(slurp(dir / "inner.json"));
  ASSERT_EQ(inner["runs"].size(), 1U) << inner.dump(2);
  EXPECT_EQ(inner["runs"][0]["kind"], "trainer");
  fs::remove_all(dir);
}

// `fuzzyrl demo --plant ib --quick`: the IB demo generates a batch data set and the
// PSO-P + AMIFS feature lists from it, the trainer runs FPSRL on them and hot-swaps into
// the controller running the real IB plant node.
// The trainer's fitness starts where the live episodes start (the benchmark's reset at
// the live setpoint 50). Its live returns are reported beside the hold's with their
// spread, not asserted better: at the quick budget a few episodes decide nothing
// (docs/notes/node.md). The report also scores the final policy and the hold on the
// real IB from 50 live test starts.
TEST(IntegrationDemo, IbQuickDemoSwapsAnFpsrlPolicyLive) {
  const fs::path dir = fs::temp_directory_path() / ("fuzzyrl_demo_ib_test_" + std::to_string(::getpid()));
  const DemoRun run = run_demo(dir, 211, "--plant ib --quick");
  ASSERT_EQ(run.rc, 0) << run.err;
  const auto report = nlohmann::json::parse(slurp(dir / "out.json"));
  ASSERT_TRUE(report.is_object());
  EXPECT_TRUE(report["ok"].get<bool>()) << report.dump(2);
  EXPECT_EQ(report["method"], "fpsrl");
  EXPECT_GE(report["swaps"].get<int>(), 1) << report.dump(2);
  ASSERT_TRUE(report["final_return"].is_number()) << report.dump(2);
  // Every deployed version ran complete episodes with a finite, negative return (IB
  // rewards are -c - 3f < 0).
  const auto final_version = report["final_version"].get<std::uint64_t>();
  bool final_seen = false;
  for (const auto& v : report["versions"]) {
    ASSERT_TRUE(v["mean_return"].is_number()) << v.dump();
    EXPECT_LT(v["mean_return"].get<double>(), 0.0) << v.dump();
    if (v["version"].get<std::uint64_t>() == final_version) final_seen = true;
  }
  EXPECT_TRUE(final_seen) << report.dump(2);
  const fs::path prov = dir / "run" / "trainer" / "policies" / ("v" + std::to_string(final_version) + ".provenance.json");
  ASSERT_TRUE(fs::exists(prov));
  const auto p = nlohmann::json::parse(slurp(prov));
  EXPECT_EQ(p["outcome"], "live");
  // The first search result: FPSRL on the paper's IB structure (2 rules, 2 features per
  // action: complexity 129), scored from live starts. (The final may be a reinstated one.)
  const auto first = nlohmann::json::parse(slurp(dir / "run" / "trainer" / "policies" / "v1.provenance.json"));
  EXPECT_EQ(first["method"], "fpsrl");
  EXPECT_EQ(first["complexity"].get<int>(), 129);
  EXPECT_EQ(first["fitness"]["ib_starts"], "live");
  EXPECT_EQ(first["fitness"]["ib_setpoint"].get<double>(), 50.0);
  EXPECT_TRUE(fs::exists(dir / "run" / "features.json"));
  // The live comparison: the hold's and the final version's episodes, with spread.
  const auto& live = report["live_vs_hold"];
  ASSERT_TRUE(live.is_object()) << report.dump(2);
  EXPECT_EQ(live["final"]["version"].get<std::uint64_t>(), final_version);
  EXPECT_EQ(live["hold"]["version"].get<std::uint64_t>(), 0U);
  // The trainer starts only after the hold's own episodes (the quick plan: 2), however
  // fast its search deploys.
  EXPECT_GE(live["hold"]["episodes"].get<int>(), 2) << live.dump();
  for (const char* side : {"hold", "final"}) {
    EXPECT_GE(live[side]["episodes"].get<int>(), 1) << side;
    EXPECT_LT(live[side]["mean_return"].get<double>(), 0.0) << side;
  }
  ASSERT_TRUE(live["gain_percent"].is_number()) << live.dump();
  const double hold = live["hold"]["mean_return"].get<double>(), fin = live["final"]["mean_return"].get<double>();
  EXPECT_NEAR(live["gain_percent"].get<double>(), 100.0 * (fin - hold) / std::fabs(hold), 1e-9);
  EXPECT_EQ(live["met"].get<bool>(), live["gain_percent"].get<double>() >= 5.0 && live["hold"]["episodes"].get<int>() >= 10 &&
                                          live["final"]["episodes"].get<int>() >= 10);
  EXPECT_TRUE(fs::exists(dir / "run" / "ib_data.csv"));
  const auto& real = report["final_real_test"];
  ASSERT_TRUE(real.is_object() && real.contains("return")) << report.dump(2);
  EXPECT_EQ(real["start"], "live");
  EXPECT_EQ(real["setpoint"].get<double>(), 50.0);
  EXPECT_EQ(real["states"].get<int>(), 50);
  EXPECT_LT(real["return"].get<double>(), 0.0) << real.dump();
  EXPECT_LT(real["hold_return"].get<double>(), 0.0) << real.dump();
  EXPECT_NE(real["return"].get<double>(), real["hold_return"].get<double>()) << real.dump();
  fs::remove_all(dir);
}

// The third plant through the same demo: data recorded live under random forces, a
// model, FPSRL, hot swap. The final version must beat the exploration live and reach
// and hold the goal from most of the registry's test starts on the real plant (the
// quick plan's runs measured 100 %).
TEST(IntegrationDemo, MountainCarQuickDemoSwapsInAPolicyThatHoldsTheGoal) {
  const fs::path dir = fs::temp_directory_path() / ("fuzzyrl_demo_mountaincar_test_" + std::to_string(::getpid()));
  const DemoRun run = run_demo(dir, 214, "--plant mountaincar --quick --no-plots");
  ASSERT_EQ(run.rc, 0) << run.err;
  const auto report = nlohmann::json::parse(slurp(dir / "out.json"));
  expect_learned_beats_exploration(report);
  if (::testing::Test::HasFatalFailure()) return;
  const auto& real = report["final_real_test"];
  ASSERT_TRUE(real.is_object() && real.contains("success_rate")) << report.dump(2);
  EXPECT_EQ(real["horizon"].get<int>(), 200);
  EXPECT_GE(real["success_rate"].get<double>(), 0.5) << real.dump();
  const auto final_version = report["final_version"].get<std::uint64_t>();
  const auto policy = nlohmann::json::parse(slurp(dir / "run" / "trainer" / "policies" / ("v" + std::to_string(final_version) + ".json")));
  EXPECT_EQ(policy["plant"], "mountaincar");
  fs::remove_all(dir);
}

}  // namespace

// Options the demo cannot honour are refused before any process starts, naming the
// option, and leave no run folder behind.
TEST(IntegrationDemo, RefusesOptionsItCannotHonour) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("fuzzyrl_demo_refusals_" + std::to_string(::getpid()));
  const std::pair<const char*, const char*> cases[] = {{"--plant ib --method fgprl --swarms 2", "--swarms"},
                                                      {"--extra-swarm sideways", "--extra-swarm"},
                                                      {"--plant ib --until-live-success 3", "--until-live-success"},
                                                      {"--method fgprl", "--method"},
                                                      {"--plant ib --method gp", "--method"},
                                                      {"--plant acrobot", "the plants with a demo"}};
  for (const auto& [args, option] : cases) {
    const DemoRun run = run_demo(dir, 212, args);
    EXPECT_NE(run.rc, 0) << args;
    EXPECT_NE(run.err.find(option), std::string::npos) << args << ": " << run.err;
    EXPECT_FALSE(fs::exists(dir / "run" / "trainer")) << args;
  }
  fs::remove_all(dir);
}
