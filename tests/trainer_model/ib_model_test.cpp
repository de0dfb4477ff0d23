// The IB world model (trainer/model/ib_model.hpp): exact features against the
// benchmark's own state, bounded open-loop rollouts, files old and new, bad input.
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "plants/dataset/dataset.hpp"
#include "plants/ib/ib_steering.hpp"
#include "trainer/model/ib_model.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {
namespace {

plants::Dataset ib_dataset(int trajectories, int steps, std::uint64_t seed) {
  plants::DatasetConfig config;
  config.plant = "ib";
  config.trajectories = trajectories;
  config.steps = steps;
  config.seed = seed;
  config.setpoints = {10, 60, 100};
  config.per_setpoint = 1;
  config.threads = 1;
  std::stringstream csv;
  plants::generate_dataset(config, csv);
  return plants::read_dataset(csv, "ib_small.csv");
}

const plants::Dataset& data() {
  static const plants::Dataset d = ib_dataset(4, 150, 5);
  return d;
}

ModelTrainConfig small_config() {
  ModelTrainConfig c = default_train_config("ib");
  c.net.hidden = {16};
  c.net.max_epochs = 15;
  c.net.patience = 15;
  c.net.batch_size = 32;
  c.threads = 2;
  return c;
}

// The default layout (features, default lags), trained briefly.
const WorldModel& default_model() {
  static const std::unique_ptr<WorldModel> m = train_world_model(data(), "ib_small.csv", small_config());
  return *m;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' does not contain '" << part << "'";
}

TEST(IbModel, DefaultIsTheFeatureLayout) {
  const nlohmann::json o = default_model().options_json();
  ASSERT_TRUE(o.is_object());
  EXPECT_EQ(o["inputs"], "features");
  EXPECT_EQ(o["lags"].get<int>(), default_train_config("ib").ib_lags);
}

// The exact features the model derives from the window are the benchmark's own
// hidden quantities: the delayed operational cost and the basic fatigue.
TEST(IbModel, DerivedQuantitiesMatchTheBenchmarkState) {
  const plants::Dataset& d = data();
  const std::vector<TrajectoryRange> trajs = trajectories(d);
  const int oc = d.column("full_oc"), fb = d.column("full_fb"), v = d.column("v"), g = d.column("g");
  ASSERT_GE(oc, 0);
  ASSERT_GE(fb, 0);
  std::vector<double> w(kIbWindowSize);
  int checked = 0;
  for (const TrajectoryRange& t : trajs) {
    for (std::size_t r = t.begin; r + 1 < t.end; ++r) {
      ib_window(d, r, t.begin, w.data());
      // full_* is the state before the row's step, i.e. the one the row observes.
      EXPECT_NEAR(ib_operational_cost(w.data(), 0), d.at(r, oc), 1e-9 * d.at(r, oc)) << r;
      EXPECT_NEAR(ib_operational_cost(w.data(), -1), d.at(r + 1, oc), 1e-9 * d.at(r + 1, oc)) << r;
      EXPECT_NEAR(ib_basic_fatigue(d.at(r, v), d.at(r, g)), d.at(r, fb), 1e-9 * (1.0 + d.at(r, fb))) << r;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

// 100 steps open loop under random actions from data windows: finite, and c, f in
// the benchmark's bands around the exact oc and fb.
TEST(IbModel, OpenLoopHundredStepsStaysFiniteAndBounded) {
  const WorldModel& m = default_model();
  const plants::Dataset& d = data();
  const std::vector<TrajectoryRange> trajs = trajectories(d);
  const int n = static_cast<int>(trajs.size());
  std::vector<double> s(static_cast<std::size_t>(n) * kIbWindowSize), nx(s.size()), a(static_cast<std::size_t>(n) * 3),
      r(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) ib_window(d, trajs[static_cast<std::size_t>(i)].begin + 40, trajs[static_cast<std::size_t>(i)].begin, &s[static_cast<std::size_t>(i) * kIbWindowSize]);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  auto ws = m.make_workspace(n);
  for (int k = 0; k < 100; ++k) {
    for (double& x : a) x = u(rng);
    m.step(*ws, n, s.data(), a.data(), nx.data(), r.data());
    for (int i = 0; i < n; ++i) {
      const double* w = &s[static_cast<std::size_t>(i) * kIbWindowSize];
      const double* o = &nx[static_cast<std::size_t>(i) * kIbWindowSize];
      const double oc = ib_operational_cost(w, -1);
      const double fb = ib_basic_fatigue(o[0], o[1]);
      ASSERT_TRUE(std::isfinite(o[4]) && std::isfinite(o[5]) && std::isfinite(r[static_cast<std::size_t>(i)])) << k;
      EXPECT_GE(o[4], oc);
      EXPECT_LE(o[4], oc + 56.0);
      EXPECT_GE(o[5], fb / 3.0 - 1e-12);
      EXPECT_LE(o[5], fb + 1e-12);
      EXPECT_LE(o[4], 5100.0);
      EXPECT_EQ(o[0], plants::ib_next_velocity(w[0], a[3 * static_cast<std::size_t>(i)]));
    }
    std::swap(s, nx);
  }
}

TEST(IbModel, FilesRoundTripBitExactForEveryLayout) {
  ModelTrainConfig legacy = small_config();
  legacy.ib_inputs = "window";
  legacy.net.max_epochs = 3;
  ModelTrainConfig rollout = small_config();
  rollout.net.max_epochs = 3;
  rollout.ib_rollout_rounds = 1;
  rollout.ib_lags = 3;
  const auto window_model = train_world_model(data(), "ib_small.csv", legacy);
  const auto rollout_model = train_world_model(data(), "ib_small.csv", rollout);
  EXPECT_TRUE(window_model->options_json().is_null());  // old files have no options either
  EXPECT_EQ(rollout_model->options_json()["lags"].get<int>(), 3);
  for (const WorldModel* m : std::vector<const WorldModel*>{&default_model(), window_model.get(), rollout_model.get()}) {
    const std::string text = world_model_to_json(*m);
    const auto back = parse_world_model(text, "m.json", "ib");
    EXPECT_EQ(world_model_to_json(*back), text);
    std::vector<double> s(kIbWindowSize), a{0.3, -0.7, 1.0}, n1(s.size()), n2(s.size());
    ib_window(data(), 60, 0, s.data());
    double r1 = 0, r2 = 0;
    auto w1 = m->make_workspace(1);
    auto w2 = back->make_workspace(1);
    m->step(*w1, 1, s.data(), a.data(), n1.data(), &r1);
    back->step(*w2, 1, s.data(), a.data(), n2.data(), &r2);
    EXPECT_EQ(n1, n2);
    EXPECT_EQ(r1, r2);
  }
}

TEST(IbModel, BadModelFilesAreRefusedWithAReason) {
  const std::string text = world_model_to_json(default_model());
  expect_contains(error_of([&] { parse_world_model(text.substr(0, text.size() - 40), "m.json", "ib"); }), "truncated");
  expect_contains(error_of([&] { parse_world_model(text, "m.json", "cartpole"); }), "model is for plant 'ib', expected 'cartpole'");
  nlohmann::json v = nlohmann::json::parse(text);
  v["format_version"] = 7;
  expect_contains(error_of([&] { parse_world_model(v.dump(), "m.json"); }), "format_version 7 is not supported");
  nlohmann::json in = nlohmann::json::parse(text);
  in["options"]["inputs"] = "tea_leaves";
  expect_contains(error_of([&] { parse_world_model(in.dump(), "m.json"); }), "options.inputs: unknown IB model inputs 'tea_leaves'");
  nlohmann::json lags = nlohmann::json::parse(text);
  lags["options"]["lags"] = 40;
  expect_contains(error_of([&] { parse_world_model(lags.dump(), "m.json"); }), "options.lags: 40 is not in [0, 21]");
  // Networks that do not fit the recorded layout (here: trained for other lags).
  nlohmann::json shape = nlohmann::json::parse(text);
  shape["options"]["lags"] = 2;
  expect_contains(error_of([&] { parse_world_model(shape.dump(), "m.json"); }), "network 'c' must map");
  // A network missing.
  nlohmann::json f = nlohmann::json::parse(text);
  f["networks"].erase("f");
  expect_contains(error_of([&] { parse_world_model(f.dump(), "m.json"); }), "networks.f: missing");
}

TEST(IbModel, BadDataSetsAreRefusedWithAReason) {
  const ModelTrainConfig c = small_config();
  plants::Dataset missing = data();
  missing.columns[static_cast<std::size_t>(missing.column("next_f"))] = "renamed";
  expect_contains(error_of([&] { train_world_model(missing, "d.csv", c); }), "missing column 'next_f'");
  plants::Dataset nan = data();
  nan.values[9 * nan.columns.size() + static_cast<std::size_t>(nan.column("c"))] = std::nan("");
  expect_contains(error_of([&] { train_world_model(nan, "d.csv", c); }), "d.csv:11: column 'c' is not a finite number");
  const plants::Dataset tiny = ib_dataset(2, 10, 1);
  expect_contains(error_of([&] { train_world_model(tiny, "d.csv", c); }), "too few rows");
  ModelTrainConfig bad = c;
  bad.ib_inputs = "nonsense";
  expect_contains(error_of([&] { train_world_model(data(), "d.csv", bad); }), "unknown IB model inputs 'nonsense'");
  bad = c;
  bad.ib_lags = 22;
  expect_contains(error_of([&] { train_world_model(data(), "d.csv", bad); }), "ib_lags: 22");
  // An IB model refuses to be evaluated on cart-pole data.
  plants::DatasetConfig cp;
  cp.plant = "cartpole";
  cp.trajectories = 3;
  cp.steps = 30;
  std::stringstream csv;
  plants::generate_dataset(cp, csv);
  const plants::Dataset cart = plants::read_dataset(csv, "cp.csv");
  expect_contains(error_of([&] { evaluate_world_model(default_model(), cart); }), "data set is for plant 'cartpole', expected 'ib'");
}

TEST(IbModel, EvalOfTheDefaultModelIsFinite) {
  const nlohmann::json r = evaluate_world_model(default_model(), data(), 100);
  EXPECT_TRUE(r["held_out"].get<bool>());
  EXPECT_GT(r["open_loop_starts"].get<int>(), 0);
  for (const char* q : {"c", "f", "reward"}) {
    for (const char* k : {"one_step_rmse", "open_loop_rmse", "open_loop_rmse_at_k"}) {
      const double e = r["quantities"][q][k].get<double>();
      EXPECT_TRUE(std::isfinite(e)) << q << " " << k;
      EXPECT_GE(e, 0.0) << q << " " << k;
    }
    EXPECT_GT(r["quantities"][q]["one_step_rmse"].get<double>(), 0.0) << q;
  }
}

}  // namespace
}  // namespace fuzzyrl::trainer
