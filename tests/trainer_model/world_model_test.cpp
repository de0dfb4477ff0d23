// World models: training on tiny data sets, exact IB rules, model files, bad input.
#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "plants/dataset/dataset.hpp"
#include "plants/ib/ib_steering.hpp"
#include "plants/registry.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {
namespace {

plants::Dataset tiny_dataset(const std::string& plant, int trajectories, int steps) {
  plants::DatasetConfig config;
  config.plant = plant;
  config.trajectories = trajectories;
  config.steps = steps;
  config.seed = 3;
  if (plant == "ib") {
    config.setpoints = {20, 70};
    config.per_setpoint = 1;
  }
  std::stringstream csv;
  plants::generate_dataset(config, csv);
  return plants::read_dataset(csv, plant + "_tiny.csv");
}

const plants::Dataset& cart_data() {
  static const plants::Dataset d = tiny_dataset("cartpole", 8, 60);
  return d;
}

const plants::Dataset& ib_data() {
  static const plants::Dataset d = tiny_dataset("ib", 4, 80);
  return d;
}

ModelTrainConfig quick_config(const std::string& plant) {
  ModelTrainConfig c = default_train_config(plant);
  c.net.hidden = {32};
  c.net.max_epochs = 300;
  c.net.patience = 300;
  c.net.batch_size = 32;
  c.threads = 2;
  return c;
}

const WorldModel& cart_model() {
  static const std::unique_ptr<WorldModel> m = train_world_model(cart_data(), "cart_tiny.csv", quick_config("cartpole"));
  return *m;
}

const WorldModel& ib_model() {
  static const std::unique_ptr<WorldModel> m = [] {
    ModelTrainConfig c = quick_config("ib");
    c.net.max_epochs = 10;
    return train_world_model(ib_data(), "ib_tiny.csv", c);
  }();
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

// Every plant of the registry has a world model the trainer can train and read back; a
// name outside it has none and is refused naming the known plants.
TEST(WorldModel, EveryRegisteredPlantHasOne) {
  for (const std::string& plant : plants::plant_names()) {
    EXPECT_TRUE(has_world_model(plant)) << plant;
    EXPECT_GT(default_train_config(plant).net.max_epochs, 0) << plant;
  }
  EXPECT_FALSE(has_world_model("acrobot"));
  try {
    (void)default_train_config("acrobot");
    ADD_FAILURE() << "acrobot has no model";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mountaincar"), std::string::npos) << e.what();
  }
}

TEST(WorldModel, CartpoleBeatsTheNoChangeBaseline) {
  const nlohmann::json r = evaluate_world_model(cart_model(), cart_data());
  // Standard deviation of one-step theta_dot change in the data: what "no change" scores.
  const plants::Dataset& d = cart_data();
  const int a = d.column("theta_dot"), b = d.column("next_theta_dot");
  double s = 0;
  for (std::size_t i = 0; i < d.rows; ++i) s += std::pow(d.at(i, b) - d.at(i, a), 2);
  const double baseline = std::sqrt(s / static_cast<double>(d.rows));
  EXPECT_TRUE(r["held_out"].get<bool>());
  EXPECT_LT(r["quantities"]["theta_dot"]["one_step_rmse"].get<double>(), 0.5 * baseline);
  EXPECT_EQ(r["open_loop_k"].get<int>(), 50);
  for (const char* q : {"theta", "theta_dot", "rho", "rho_dot", "goal"}) {
    ASSERT_TRUE(r["quantities"].contains(q)) << q;
    EXPECT_TRUE(std::isfinite(r["quantities"][q]["open_loop_rmse"].get<double>())) << q;
  }
}

TEST(WorldModel, CartpoleWrapsThetaAndGivesProbabilityReward) {
  const WorldModel& m = cart_model();
  auto ws = m.make_workspace(2);
  const double states[8] = {3.1, 8.0, 0.0, 0.0, -3.1, -8.0, 0.0, 0.0};
  const double actions[2] = {30.0, -30.0};
  double next[8], rewards[2];
  m.step(*ws, 2, states, actions, next, rewards);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE(std::abs(next[4 * i]), M_PI);
    EXPECT_GE(rewards[i], -1.0);
    EXPECT_LE(rewards[i], 0.0);
  }
}

TEST(WorldModel, IbAppliesTheExactSteeringRulesAndShiftsTheWindow) {
  const WorldModel& m = ib_model();
  ASSERT_EQ(m.state_size(), 180U);
  std::vector<double> window(180);
  for (std::size_t i = 0; i < window.size(); ++i) window[i] = 1.0 + static_cast<double>(i % 97);
  window[0] = 99.5;  // v near the top: the clip must apply
  const double action[3] = {1.0, -0.4, 2.0};
  std::vector<double> next(180);
  double reward = 0;
  auto ws = m.make_workspace(1);
  m.step(*ws, 1, window.data(), action, next.data(), &reward);
  EXPECT_EQ(next[0], plants::ib_next_velocity(window[0], action[0]));
  EXPECT_EQ(next[0], 100.0);
  EXPECT_EQ(next[1], plants::ib_next_gain(window[1], action[1]));
  EXPECT_EQ(next[2], plants::ib_next_shift(window[2], action[2]));
  EXPECT_EQ(next[3], window[3]);  // p held
  EXPECT_GE(next[4], 0.0);
  EXPECT_GE(next[5], 0.0);
  EXPECT_DOUBLE_EQ(reward, -next[4] - 3.0 * next[5]);
  for (std::size_t i = 6; i < 180; ++i) EXPECT_EQ(next[i], window[i - 6]) << i;
}

TEST(WorldModel, IbEvalReportsCAndF) {
  const nlohmann::json r = evaluate_world_model(ib_model(), ib_data(), 20);
  EXPECT_EQ(r["open_loop_k"].get<int>(), 20);
  EXPECT_GT(r["open_loop_starts"].get<int>(), 0);
  for (const char* q : {"c", "f", "reward"}) {
    EXPECT_GT(r["quantities"][q]["one_step_rmse"].get<double>(), 0.0) << q;
  }
}

TEST(WorldModel, FileRoundTripIsBitExact) {
  for (const WorldModel* m : {&cart_model(), &ib_model()}) {
    const std::string text = world_model_to_json(*m);
    const auto back = parse_world_model(text, "m.json", m->plant());
    EXPECT_EQ(world_model_to_json(*back), text);
    // The same inputs give the same outputs, bit for bit.
    std::vector<double> s(m->state_size(), 0.3), a(m->action_size(), 0.5), n1(s.size()), n2(s.size());
    double r1 = 0, r2 = 0;
    auto w1 = m->make_workspace(1);
    auto w2 = back->make_workspace(1);
    m->step(*w1, 1, s.data(), a.data(), n1.data(), &r1);
    back->step(*w2, 1, s.data(), a.data(), n2.data(), &r2);
    EXPECT_EQ(n1, n2);
    EXPECT_EQ(r1, r2);
  }
}

TEST(WorldModel, BadModelFilesAreRefusedWithAReason) {
  const std::string text = world_model_to_json(cart_model());
  EXPECT_NE(error_of([&] { parse_world_model(text.substr(0, text.size() / 2), "m.json"); }).find("truncated"), std::string::npos);
  nlohmann::json j = nlohmann::json::parse(text);
  j["format_version"] = 2;
  EXPECT_NE(error_of([&] { parse_world_model(j.dump(), "m.json"); }).find("format_version 2 is not supported"), std::string::npos);
  EXPECT_NE(error_of([&] { parse_world_model(text, "m.json", "ib"); }).find("model is for plant 'cartpole', expected 'ib'"),
            std::string::npos);
  nlohmann::json k = nlohmann::json::parse(text);
  k["format"] = "something.else";
  EXPECT_NE(error_of([&] { parse_world_model(k.dump(), "m.json"); }).find("format"), std::string::npos);
  nlohmann::json g = nlohmann::json::parse(text);
  g["networks"].erase("goal");
  EXPECT_NE(error_of([&] { parse_world_model(g.dump(), "m.json"); }).find("networks.goal: missing"), std::string::npos);
  EXPECT_NE(error_of([] { load_world_model("/nonexistent/m.json"); }).find("cannot open"), std::string::npos);
  // format_version was read through get<int>(): 4294967297 passed as 1.
  nlohmann::json v = nlohmann::json::parse(text);
  v["format_version"] = 4294967297ULL;
  EXPECT_NE(error_of([&] { parse_world_model(v.dump(), "m.json"); }).find("format_version 4294967297 is not supported"),
            std::string::npos);
  // A short in_mean was reported as a wrong in_scale.
  nlohmann::json s = nlohmann::json::parse(text);
  s["networks"]["goal"]["in_mean"].erase(0);
  const std::string short_mean = error_of([&] { parse_world_model(s.dump(), "m.json"); });
  EXPECT_NE(short_mean.find("in_mean"), std::string::npos) << short_mean;
  EXPECT_EQ(short_mean.find("in_scale"), std::string::npos) << short_mean;
  // A byte-order mark is skipped; a directory is named as one.
  EXPECT_NO_THROW(parse_world_model("\xEF\xBB\xBF" + text, "m.json"));
  const std::string dir = testing::TempDir() + "/model_is_a_directory.json";
  std::filesystem::create_directories(dir);
  EXPECT_NE(error_of([&] { load_world_model(dir); }).find("is a directory, not a file"), std::string::npos);
  // A training record nesting 200,000 levels overflowed the stack where it was copied.
  std::string deep = text;
  deep.insert(deep.rfind('}'), R"(, "deep": )" + std::string(200000, '[') + std::string(200000, ']'));
  EXPECT_NE(error_of([&] { parse_world_model(deep, "m.json"); }).find("m.json: JSON nests deeper than 64 levels"),
            std::string::npos);
}

// Found by tests/fuzz (fuzz_world_model): a number beyond the double range escaped as
// nlohmann's out_of_range, a message naming neither the file nor what is wrong.
TEST(WorldModel, NumberBeyondTheDoubleRangeIsRefusedNamingTheFile) {
  std::string text = world_model_to_json(cart_model());
  text.insert(text.rfind('}'), R"(, "huge": 1e999)");
  try {
    parse_world_model(text, "m.json");
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("m.json: a number is out of the double range"), std::string::npos) << e.what();
  }
  // A weight finite as a double but beyond the float range the networks run in.
  nlohmann::json j = nlohmann::json::parse(world_model_to_json(cart_model()));
  j["networks"]["goal"]["layers"][0]["weight"][0] = 1e300;
  EXPECT_NE(error_of([&] { parse_world_model(j.dump(), "m.json"); }).find("networks.goal: layers[0].weight[0]: 1e+300 is out of the float range"),
            std::string::npos);
}

TEST(WorldModel, CartpoleRewardModesAndSupport) {
  const WorldModel& m = cart_model();
  const nlohmann::json opt = m.options_json();
  ASSERT_TRUE(opt.is_object());
  EXPECT_EQ(opt["reward"], "exact");  // the default
  ASSERT_TRUE(opt.contains("support"));
  // Exact reward: 0 in the goal region of the predicted next state, else -1.
  auto w = m.make_workspace(2);
  std::vector<double> s{0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0}, a{0.0, 0.0}, n(8);
  double r[2];
  m.step(*w, 2, s.data(), a.data(), n.data(), r);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(r[i], m.in_goal(n.data() + 4 * i) ? 0.0 : -1.0);
  // Support (default mode "absorb"): a state outside the recorded ranges stays
  // where it is with reward -1, even one whose rho is in the goal band.
  EXPECT_EQ(opt["support"]["mode"], "absorb");
  std::vector<double> far{0.0, 1e3, 0.0, 1e3}, nf(4);
  double rf = 0;
  m.step(*w, 1, far.data(), a.data(), nf.data(), &rf);
  EXPECT_EQ(nf, far);
  EXPECT_EQ(rf, -1.0);
  // Mode "clip" (files written before "mode" existed): clipped back into the ranges.
  nlohmann::json clip = nlohmann::json::parse(world_model_to_json(m));
  clip["options"]["support"].erase("mode");
  const auto mc = parse_world_model(clip.dump(), "clip.json");
  EXPECT_EQ(mc->options_json()["support"]["mode"], "clip");
  mc->step(*w, 1, far.data(), a.data(), nf.data(), &rf);
  for (std::size_t k = 1; k < 4; ++k) {
    EXPECT_GE(nf[k], opt["support"]["lo"][k].get<double>());
    EXPECT_LE(nf[k], opt["support"]["hi"][k].get<double>());
  }
  clip["options"]["support"]["mode"] = "wrap";
  EXPECT_NE(error_of([&] { parse_world_model(clip.dump(), "m.json"); }).find("options.support.mode"), std::string::npos);
  // The paper's goal network and the gated form, on the same networks.
  const auto g = with_cartpole_reward(m, CartpoleReward::kGoalNetwork);
  const auto gg = with_cartpole_reward(m, CartpoleReward::kGoalGated);
  EXPECT_EQ(g->options_json()["reward"], "goal_network");
  double rg[2], rgg[2];
  std::vector<double> ng(8), ngg(8);
  g->step(*w, 2, s.data(), a.data(), ng.data(), rg);
  gg->step(*w, 2, s.data(), a.data(), ngg.data(), rgg);
  EXPECT_EQ(ng, n);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(rg[i], -1.0);
    EXPECT_LE(rg[i], 0.0);
    EXPECT_EQ(rgg[i], m.in_goal(n.data() + 4 * i) ? rg[i] : -1.0);
  }
  // Round trip keeps the mode; a file without "options" (older writer) loads as
  // exact without clipping; a bad mode is refused.
  const auto back = parse_world_model(world_model_to_json(*g), "m.json");
  EXPECT_EQ(back->options_json()["reward"], "goal_network");
  nlohmann::json old = nlohmann::json::parse(world_model_to_json(m));
  old.erase("options");
  const auto o = parse_world_model(old.dump(), "old.json");
  EXPECT_EQ(o->options_json()["reward"], "exact");
  EXPECT_FALSE(o->options_json().contains("support"));
  nlohmann::json bad = nlohmann::json::parse(world_model_to_json(m));
  bad["options"]["reward"] = "nonsense";
  EXPECT_NE(error_of([&] { parse_world_model(bad.dump(), "m.json"); }).find("options.reward"), std::string::npos);
  EXPECT_NE(error_of([&] { with_cartpole_reward(ib_model(), CartpoleReward::kExact); }).find("plant 'ib'"), std::string::npos);
}

TEST(WorldModel, BadDataSetsAreRefusedWithAReason) {
  // Wrong plant.
  EXPECT_NE(error_of([] { check_dataset(cart_data(), "ib", "d.csv"); }).find("data set is for plant 'cartpole', expected 'ib'"),
            std::string::npos);
  // Too few rows.
  EXPECT_NE(error_of([] { check_dataset(cart_data(), "cartpole", "d.csv", 100000); }).find("too few rows"), std::string::npos);
  // A missing column.
  plants::Dataset missing = cart_data();
  missing.columns[static_cast<std::size_t>(missing.column("next_rho"))] = "renamed";
  EXPECT_NE(error_of([&] { check_dataset(missing, "cartpole", "d.csv"); }).find("missing column 'next_rho'"), std::string::npos);
  // A NaN, reported with its line.
  plants::Dataset nan = cart_data();
  nan.values[5 * nan.columns.size() + static_cast<std::size_t>(nan.column("force"))] = std::nan("");
  EXPECT_NE(error_of([&] { check_dataset(nan, "cartpole", "d.csv"); }).find("d.csv:7: column 'force' is not a finite number"),
            std::string::npos);
  // Training refuses the same.
  EXPECT_THROW(train_world_model(nan, "d.csv", quick_config("cartpole")), std::runtime_error);
}

TEST(WorldModel, IbWindowPadsTheTrajectoryStart) {
  const plants::Dataset& d = ib_data();
  std::vector<double> w(180);
  ib_window(d, 3, 0, w.data());
  const int v = d.column("v");
  EXPECT_EQ(w[0], d.at(3, v));
  EXPECT_EQ(w[6], d.at(2, v));
  EXPECT_EQ(w[6 * 3], d.at(0, v));
  EXPECT_EQ(w[6 * 29], d.at(0, v));
}

// The default cart-pole model is one joint network (file key d_state); the paper's
// four one-output networks are still trained on request and still load.
TEST(WorldModel, CartpoleJointAndSeparateLayouts) {
  const nlohmann::json joint = nlohmann::json::parse(world_model_to_json(cart_model()));
  EXPECT_TRUE(joint["networks"].contains("d_state"));
  EXPECT_FALSE(joint["networks"].contains("d_theta"));
  ModelTrainConfig c = quick_config("cartpole");
  c.cartpole_joint = false;
  const auto separate = train_world_model(cart_data(), "cart_tiny.csv", c);
  const std::string text = world_model_to_json(*separate);
  const nlohmann::json j = nlohmann::json::parse(text);
  for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot", "goal"}) EXPECT_TRUE(j["networks"].contains(n)) << n;
  EXPECT_FALSE(j["networks"].contains("d_state"));
  EXPECT_EQ(world_model_to_json(*parse_world_model(text, "m.json", "cartpole")), text);
  // Both layouts learn the same dynamics: their one-step errors are of one size.
  const double e_joint = evaluate_world_model(cart_model(), cart_data())["quantities"]["theta_dot"]["one_step_rmse"].get<double>();
  const double e_sep = evaluate_world_model(*separate, cart_data())["quantities"]["theta_dot"]["one_step_rmse"].get<double>();
  EXPECT_LT(e_joint, 3.0 * e_sep);
  EXPECT_LT(e_sep, 3.0 * e_joint);
  // A joint network of the wrong width is refused with its name.
  nlohmann::json bad = joint;
  bad["networks"]["d_state"] = network_to_json(make_network(6, {4}, 3, OutputKind::kLinear, 1));
  EXPECT_NE(error_of([&] { parse_world_model(bad.dump(), "m.json"); }).find("d_state"), std::string::npos);
}

}  // namespace
}  // namespace fuzzyrl::trainer
