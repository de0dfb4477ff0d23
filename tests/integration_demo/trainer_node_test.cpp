// The trainer node offline (publish = false, no DDS) on tiny generated data sets:
// FGPRL on the cart-pole and on the IB writes policies with provenance and a
// front.json of every front member; the configuration refusals name the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/policy.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::trainer {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

class TrainerNodeOffline : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fuzzyrl_trainer_node_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string make_data(const std::string& plant, int trajectories, int steps) {
    plants::DatasetConfig dc;
    dc.plant = plant;
    dc.trajectories = trajectories;
    dc.steps = steps;
    dc.seed = 7;
    dc.threads = 2;
    const std::string path = (dir_ / (plant + "_data.csv")).string();
    std::ofstream out(path);
    plants::generate_dataset(dc, out);
    return path;
  }

  // A tiny, seeded FGPRL budget.
  TrainerNodeConfig tiny(const std::string& plant, const std::string& data) {
    TrainerNodeConfig c;
    c.plant = plant;
    c.search.method = SearchMethod::kFgprl;
    c.data.path = data;
    c.run_dir = (dir_ / "run").string();
    c.dds.publish = false;
    c.deploy.margin = 0.0;
    c.seed = 3;
    c.model.epochs = 3;
    c.model.patience = 2;
    c.search.fgprl.population = 8;
    c.search.fgprl.generations = 2;
    c.search.rounds = 2;
    c.search.fgprl.tune_particles = 3;
    c.search.fgprl.tune_iterations = 1;
    c.search.fgprl.max_rules = 2;
    c.fitness.n_states = 4;
    c.fitness.horizon = 20;
    c.threads = 2;
    return c;
  }

  // At least one published fgprl policy with provenance, and a front of every member.
  void check_run(const TrainerNodeConfig& c, const nlohmann::json& summary) {
    const fs::path run(c.run_dir);
    ASSERT_TRUE(summary["published"].is_array());
    ASSERT_GE(summary["published"].size(), 1u) << summary.dump(2);
    for (const auto& p : summary["published"]) {
      EXPECT_EQ(p["method"], "fgprl");
      EXPECT_EQ(p["outcome"], "offline");
      const auto version = p["version"].get<std::uint64_t>();
      const fs::path file = run / "policies" / ("v" + std::to_string(version) + ".json");
      ASSERT_TRUE(fs::exists(file));
      const policy::Policy pol = policy::read_policy_file(file.string());
      EXPECT_EQ(pol.plant, c.plant);
      EXPECT_EQ(pol.version, version);
      const auto prov = read_json(run / "policies" / ("v" + std::to_string(version) + ".provenance.json"));
      EXPECT_EQ(prov["method"], "fgprl");
      for (const char* f : {"data", "model", "seed", "evaluations", "model_fitness", "complexity", "population", "generations"}) {
        EXPECT_TRUE(prov.contains(f)) << f;
      }
      EXPECT_EQ(prov["complexity"].get<int>(), policy::complexity(pol));
      EXPECT_TRUE(std::isfinite(prov["model_fitness"].get<double>()));
    }
    const auto front = read_json(run / "front.json");
    EXPECT_EQ(front["format"], "fuzzyrl.front");
    EXPECT_EQ(front["method"], "fgprl");
    ASSERT_GE(front["points"].size(), 1u);
    EXPECT_EQ(front["points"].size(), summary["front_size"].get<std::size_t>());
    int prev_complexity = -1;
    double prev_fitness = -std::numeric_limits<double>::infinity();
    bool has_published = false;
    for (const auto& pt : front["points"]) {
      const int cx = pt["complexity"].get<int>();
      const double f = pt["model_fitness"].get<double>();
      EXPECT_GT(cx, prev_complexity);  // a Pareto front: complexity up, fitness up
      EXPECT_GT(f, prev_fitness);
      prev_complexity = cx;
      prev_fitness = f;
      has_published = has_published || !pt["version"].is_null();
    }
    EXPECT_TRUE(has_published) << front.dump() << summary["published"].dump();
    // The last published one is the best member of the front.
    EXPECT_DOUBLE_EQ(summary["published"].back()["model_fitness"].get<double>(), prev_fitness);
    EXPECT_TRUE(fs::exists(run / "model.json"));
    EXPECT_TRUE(fs::exists(run / "curve.csv"));
  }

  fs::path dir_;
};

TEST_F(TrainerNodeOffline, FgprlOnCartpolePublishesTheBestFrontMember) {
  const auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  const nlohmann::json summary = run_trainer(c, {});
  check_run(c, summary);
  EXPECT_EQ(summary["method"], "fgprl");
  EXPECT_EQ(summary["rounds"].get<int>(), 2);
}

TEST_F(TrainerNodeOffline, FgprlOnIbFromADataFile) {
  auto c = tiny("ib", make_data("ib", 4, 50));
  c.fitness.horizon = 10;
  const nlohmann::json summary = run_trainer(c, {});
  check_run(c, summary);
}

TEST_F(TrainerNodeOffline, FpsrlOnIbWithAFeaturesFile) {
  auto c = tiny("ib", make_data("ib", 4, 50));
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.features_path = (dir_ / "features.json").string();
  std::ofstream(c.search.fpsrl.features_path) << R"({"format": "fuzzyrl.features", "format_version": 1, "plant": "ib",
    "features": {"delta_v": ["h@0", "c@8"], "delta_g": ["c@11", "g@1"], "delta_h": ["g@13", "h@7"]}})";
  c.search.fpsrl.top = 1;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 4;
  c.search.fpsrl.iterations = 2;
  c.fitness.horizon = 10;
  const nlohmann::json summary = run_trainer(c, {});
  ASSERT_GE(summary["published"].size(), 1u) << summary.dump(2);
  for (const auto& p : summary["published"]) {
    EXPECT_EQ(p["method"], "fpsrl");
    EXPECT_EQ(p["complexity"].get<int>(), 99);  // the paper's IB layout: 2 rules, 1 feature per action
  }
  // A features file of another size for --top is refused before any training.
  c.search.fpsrl.top = 3;
  c.run_dir = (dir_ / "run2").string();
  EXPECT_THROW(run_trainer(c, {}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "run2" / "model.json"));
}

TEST_F(TrainerNodeOffline, FgprlOnIbFromResetStarts) {
  // 8 trajectories: 4 reset starts for training and 4 disjoint ones for testing.
  auto c = tiny("ib", make_data("ib", 8, 40));
  c.fitness.horizon = 10;
  c.fitness.ib_starts = IbStarts::kReset;
  const nlohmann::json summary = run_trainer(c, {});
  check_run(c, summary);
  const auto version = summary["published"].back()["version"].get<std::uint64_t>();
  const auto prov = read_json(fs::path(c.run_dir) / "policies" / ("v" + std::to_string(version) + ".provenance.json"));
  EXPECT_EQ(prov["fitness"]["ib_starts"], "reset");
  // Too few trajectories for the asked start states: refused with the count.
  c.fitness.n_states = 5;
  c.run_dir = (dir_ / "run2").string();
  try {
    run_trainer(c, {});
    ADD_FAILURE() << "5 reset starts from 8 trajectories were accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectories"), std::string::npos) << e.what();
  }
}

// Live starts at the live setpoint with the undiscounted return (the IB demo's fitness):
// the published provenance says so, and more start states than the data set has
// trajectories are fine (they are the plant's own resets).
TEST_F(TrainerNodeOffline, FgprlOnIbFromLiveStartsUndiscounted) {
  auto c = tiny("ib", make_data("ib", 2, 40));
  c.fitness.horizon = 10;
  c.fitness.n_states = 6;
  c.fitness.ib_starts = IbStarts::kLive;
  c.fitness.ib_setpoint = 60;
  c.fitness.gamma = 1;
  const nlohmann::json summary = run_trainer(c, {});
  check_run(c, summary);
  const auto version = summary["published"].back()["version"].get<std::uint64_t>();
  const auto prov = read_json(fs::path(c.run_dir) / "policies" / ("v" + std::to_string(version) + ".provenance.json"));
  EXPECT_EQ(prov["fitness"]["ib_starts"], "live");
  EXPECT_EQ(prov["fitness"]["ib_setpoint"].get<double>(), 60.0);
  EXPECT_EQ(prov["fitness"]["gamma"].get<double>(), 1.0);
  EXPECT_EQ(prov["model_states"]["ib_setpoint"].get<double>(), 60.0);
  c.fitness.ib_setpoint = 120;
  c.run_dir = (dir_ / "run2").string();
  EXPECT_THROW(run_trainer(c, {}), std::invalid_argument);
}

// Pruning below the personal bests (the default) stops rollouts early and changes
// nothing the search finds: the same published versions with the same fitness.
TEST_F(TrainerNodeOffline, FpsrlPrunesWithoutChangingWhatItFinds) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 6;
  c.search.fpsrl.iterations = 4;
  c.search.rounds = 3;
  c.fitness.horizon = 60;
  const nlohmann::json pruned = run_trainer(c, {});
  c.search.fpsrl.prune = false;
  c.run_dir = (dir_ / "run2").string();
  const nlohmann::json full = run_trainer(c, {});
  EXPECT_GT(pruned["pruned_evaluations"].get<std::uint64_t>(), 0u) << pruned.dump(2);
  EXPECT_EQ(full["pruned_evaluations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(pruned["evaluations"], full["evaluations"]);
  ASSERT_EQ(pruned["published"].size(), full["published"].size());
  for (std::size_t k = 0; k < full["published"].size(); ++k) {
    EXPECT_EQ(pruned["published"][k]["model_fitness"], full["published"][k]["model_fitness"]) << k;
  }
  EXPECT_EQ(pruned["best_model_fitness"], full["best_model_fitness"]);
}

// CMA-ES as the rounds' optimizer: one search continued across the rounds, its floors
// changing nothing in what it finds (evaluations may differ: pruned candidates that
// turn out to be needed are scored again).
TEST_F(TrainerNodeOffline, FpsrlWithCmaesContinuesOneSearchAndItsFloorsChangeNothing) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.method = SearchMethod::kFpsrl;
  c.search.optimizer = Optimizer::kCmaes;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 6;
  c.search.fpsrl.iterations = 5;
  c.search.rounds = 3;
  c.fitness.horizon = 60;
  const nlohmann::json pruned = run_trainer(c, {});
  c.search.fpsrl.prune = false;
  c.run_dir = (dir_ / "run2").string();
  const nlohmann::json full = run_trainer(c, {});
  EXPECT_EQ(pruned["optimizer"], "cmaes");
  EXPECT_EQ(full["pruned_evaluations"].get<std::uint64_t>(), 0u);
  EXPECT_GE(full["evaluations"].get<std::uint64_t>(), 3u * 30u - 3u * 12u) << "about 30 evaluations per round";
  ASSERT_EQ(pruned["published"].size(), full["published"].size());
  for (std::size_t k = 0; k < full["published"].size(); ++k) {
    EXPECT_EQ(pruned["published"][k]["model_fitness"], full["published"][k]["model_fitness"]) << k;
  }
  EXPECT_EQ(pruned["best_model_fitness"], full["best_model_fitness"]);
}

// FGPRL's final tuning with CMA-ES: a front as with the swarm, and no member worse than
// before its tuning.
TEST_F(TrainerNodeOffline, FgprlTunesItsFrontWithCmaes) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.optimizer = Optimizer::kCmaes;
  c.search.fgprl.tune_particles = 6;
  c.search.fgprl.tune_iterations = 4;
  const nlohmann::json summary = run_trainer(c, {});
  check_run(c, summary);
  EXPECT_EQ(summary["optimizer"], "cmaes");
}

TEST_F(TrainerNodeOffline, FpsrlLineagesTakeTheRoundsInTurn) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 4;
  c.search.fpsrl.iterations = 2;
  c.search.rounds = 5;
  c.search.fpsrl.lineages = 2;
  const nlohmann::json summary = run_trainer(c, {});
  std::ifstream events(fs::path(c.run_dir) / "events.jsonl");
  std::vector<int> lineage;
  std::vector<double> best, round_best;
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["event"] != "search") continue;
    lineage.push_back(e["lineage"].get<int>());
    best.push_back(e["best_model_fitness"].get<double>());
    round_best.push_back(e["round_model_fitness"].get<double>());
  }
  EXPECT_EQ(lineage, (std::vector<int>{0, 1, 0, 1, 0}));
  for (std::size_t i = 0; i < best.size(); ++i) {
    // The overall best is the best round so far, of whichever lineage.
    EXPECT_DOUBLE_EQ(best[i], *std::max_element(round_best.begin(), round_best.begin() + static_cast<std::ptrdiff_t>(i) + 1));
    // A lineage never gets worse: it continues from its own best.
    if (i >= 2) {
      EXPECT_GE(round_best[i], round_best[i - 2]);
    }
  }
  ASSERT_GE(summary["published"].size(), 1u);
  const auto version = summary["published"].back()["version"].get<std::uint64_t>();
  const auto prov = read_json(fs::path(c.run_dir) / "policies" / ("v" + std::to_string(version) + ".provenance.json"));
  EXPECT_EQ(prov["lineages"].get<int>(), 2);
}

// restart_stalled: a round that did not improve its lineage's best by 0.1 % makes the
// next round start a fresh swarm from that best, so the best never gets worse.
TEST_F(TrainerNodeOffline, FpsrlRestartsAStalledSwarmFromItsBest) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 4;
  c.search.fpsrl.iterations = 2;
  c.search.rounds = 8;
  c.search.fpsrl.restart_stalled = true;
  const nlohmann::json summary = run_trainer(c, {});
  std::ifstream events(fs::path(c.run_dir) / "events.jsonl");
  std::vector<double> round_best;
  std::vector<bool> restarted;
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["event"] != "search") continue;
    round_best.push_back(e["round_model_fitness"].get<double>());
    restarted.push_back(e["restarted"].get<bool>());
  }
  ASSERT_EQ(round_best.size(), 8u);
  EXPECT_FALSE(restarted[0]);
  int stalls = 0;
  for (std::size_t i = 1; i < round_best.size(); ++i) {
    EXPECT_GE(round_best[i], round_best[i - 1]) << "round " << i;  // a restart starts from the best
    const double before = *std::max_element(round_best.begin(), round_best.begin() + static_cast<std::ptrdiff_t>(i));
    const bool stalled = !(round_best[i] - before > 1e-3 * std::abs(before));
    stalls += stalled ? 1 : 0;
    if (i + 1 < round_best.size()) {
      EXPECT_EQ(restarted[i + 1], stalled) << "round " << i + 1;
    }
  }
  EXPECT_GE(stalls, 1) << "the tiny budget is expected to stall at least once";
  EXPECT_EQ(summary["restarts"].get<int>(), stalls);
}

// best_lineage_after: the lineages take the first rounds in turn, then every round
// continues the one whose best model fitness leads at that moment.
TEST_F(TrainerNodeOffline, FpsrlContinuesTheBestLineageAfterTheTurns) {
  auto c = tiny("cartpole", make_data("cartpole", 6, 30));
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.rules = 2;
  c.search.fpsrl.particles = 4;
  c.search.fpsrl.iterations = 2;
  c.search.rounds = 7;
  c.search.fpsrl.lineages = 3;
  c.search.fpsrl.best_lineage_after = 3;
  run_trainer(c, {});
  std::ifstream events(fs::path(c.run_dir) / "events.jsonl");
  std::vector<std::size_t> lineage_of;
  std::vector<double> best_of(3, -std::numeric_limits<double>::infinity());
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["event"] != "search") continue;
    const auto round = lineage_of.size();
    const auto lin = e["lineage"].get<std::size_t>();
    if (round < 3) {
      EXPECT_EQ(lin, round) << "the first rounds take turns";
    } else {
      const auto leader = static_cast<std::size_t>(std::max_element(best_of.begin(), best_of.end()) - best_of.begin());
      EXPECT_EQ(lin, leader) << "round " << round << " continues the leading lineage";
    }
    best_of[lin] = std::max(best_of[lin], e["round_model_fitness"].get<double>());
    lineage_of.push_back(lin);
  }
  ASSERT_EQ(lineage_of.size(), 7u);
  // It needs lineages to choose from.
  c.search.fpsrl.lineages = 1;
  EXPECT_THROW(run_trainer(c, {}), std::invalid_argument);
}

TEST_F(TrainerNodeOffline, RefusesWhatItCannotDo) {
  auto c = tiny("cartpole", "unused.csv");
  EXPECT_THROW(parse_search_method("nope"), std::invalid_argument);
  EXPECT_EQ(parse_search_method(search_method_name(SearchMethod::kFgprl)), SearchMethod::kFgprl);
  c = tiny("ib", "unused.csv");
  c.search.method = SearchMethod::kFpsrl;  // the IB's FPSRL layout needs feature lists
  try {
    run_trainer(c, {});
    ADD_FAILURE() << "ib + fpsrl without features was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("features"), std::string::npos) << e.what();
  }
  c = tiny("ib", "");
  c.data.record_seconds = 5;
  c.dds.publish = true;
  try {
    run_trainer(c, {});
    ADD_FAILURE() << "ib + record was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("record"), std::string::npos) << e.what();
  }
  c = tiny("cartpole", "unused.csv");
  c.search.fgprl.population = 1;
  EXPECT_THROW(run_trainer(c, {}), std::invalid_argument);
  c = tiny("cartpole", "unused.csv");
  c.search.fpsrl.lineages = 0;
  EXPECT_THROW(run_trainer(c, {}), std::invalid_argument);
  // Searching until the pole holds needs live episodes (record), a goal (the cart-pole)
  // and a bound on the extra rounds (search_seconds).
  auto expect_refused = [](const TrainerNodeConfig& cfg, const std::string& naming) {
    try {
      run_trainer(cfg, {});
      ADD_FAILURE() << "accepted; expected a refusal naming '" << naming << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(naming), std::string::npos) << e.what();
    }
  };
  c = tiny("cartpole", "unused.csv");
  c.live.until_success = 3;
  c.search.seconds = 10;
  expect_refused(c, "record");
  c = tiny("cartpole", "");
  c.data.record_seconds = 5;
  c.dds.publish = true;
  c.live.until_success = 3;
  expect_refused(c, "search_seconds");
  c = tiny("ib", "unused.csv");
  c.live.until_success = 3;
  c.search.seconds = 10;
  expect_refused(c, "has no goal to hold");
  c = tiny("cartpole", "unused.csv");
  c.live.until_success = -1;
  expect_refused(c, "until_live_success");
  // A fresh swarm for the extra rounds needs extra rounds (and FPSRL).
  c = tiny("cartpole", "unused.csv");
  c.search.method = SearchMethod::kFpsrl;
  c.search.fpsrl.fresh_extra_swarm = true;
  expect_refused(c, "fresh_extra_swarm");
  // The fitness terms beyond the paper: for a plant with a goal (shaping: with a pole
  // tip), never negative.
  c = tiny("cartpole", "unused.csv");
  c.fitness.goal_shaping = -1;
  expect_refused(c, "goal_shaping");
  c = tiny("ib", "unused.csv");
  c.fitness.goal_shaping = 1;
  expect_refused(c, "has no pole tip");
  c = tiny("ib", "unused.csv");
  c.fitness.failure_penalty = 10;
  expect_refused(c, "has no goal to end in");
}

}  // namespace
}  // namespace fuzzyrl::trainer
