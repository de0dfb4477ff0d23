// Fitness engine: F as the paper defines it, thread-count independence, batching,
// no allocation in the rollout loop, real-plant rollouts, start states, PSO-P.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "plants/dataset/dataset.hpp"
#include "plants/plant.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/pso/pso.hpp"
#include "tests/support/alloc_guard.hpp"

namespace fuzzyrl::trainer {
namespace {

// A model with random (untrained) networks: the engine's arithmetic is what is tested.
// `support` (cart-pole): a state leaving |theta_dot|, |rho|, |rho_dot| <= support is
// absorbed there (0: no support box).
std::shared_ptr<const WorldModel> random_model(const std::string& plant, double support = 0) {
  nlohmann::json nets;
  if (plant == "cartpole") {
    for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) {
      Network net = make_network(6, {16, 16}, 1, OutputKind::kLinear, 7);
      net.out_scale(0) = 0.05F;  // small changes per step
      nets[n] = network_to_json(net);
    }
    nets["goal"] = network_to_json(make_network(6, {8}, 1, OutputKind::kLogistic, 8));
  } else {
    for (const char* n : {"c", "f"}) {
      Network net = make_network(186, {16}, 1, OutputKind::kLinear, 9);
      net.in_scale.setConstant(50.0F);
      net.out_mean(0) = 100.0F;
      net.out_scale(0) = 10.0F;
      nets[n] = network_to_json(net);
    }
  }
  nlohmann::json j{{"format", kModelFormat}, {"format_version", kModelFormatVersion}, {"plant", plant}, {"networks", nets}};
  if (support > 0) {
    j["options"] = {{"reward", "exact"},
                    {"support", {{"lo", {-4.0, -support, -support, -support}}, {"hi", {4.0, support, support, support}}, {"mode", "absorb"}}}};
  }
  return parse_world_model(j.dump(), "random_model.json", plant);
}

std::vector<policy::CompiledPolicy> random_policies(const policy::PlantSpec& spec, int n) {
  std::vector<policy::CompiledPolicy> out;
  policy::RandomPolicyOptions options;
  if (spec.name == "ib") {
    options.inputs = {"v@0", "g@0", "h@0", "f@0", "c@0"};
    options.inputs_per_rule = 2;
    options.center_low = 0;
    options.center_high = 100;
    options.sigma_low = 5;
    options.sigma_high = 50;
  } else {
    options.center_low = -3;
    options.center_high = 3;
  }
  for (int i = 0; i < n; ++i) out.push_back(policy::CompiledPolicy::compile(policy::random_policy(spec, 100 + static_cast<std::uint64_t>(i), options), spec));
  return out;
}

std::vector<FitnessResult> run(FitnessEngine& engine, const std::vector<policy::CompiledPolicy>& pols) {
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& p : pols) ptrs.push_back(&p);
  std::vector<FitnessResult> out(pols.size());
  engine.evaluate(ptrs, out);
  return out;
}

FitnessSetup cart_setup(int threads, int horizon = 60) {
  FitnessSetup s;
  s.plant = "cartpole";
  s.horizon = horizon;
  s.n_states = 100;
  s.threads = threads;
  return s;
}

// An IB data set at setpoints 30 and 80, `per_setpoint` trajectories each.
plants::Dataset make_ib_data(int per_setpoint, int steps, const std::string& name) {
  plants::DatasetConfig c;
  c.plant = "ib";
  c.trajectories = 2 * per_setpoint;
  c.steps = steps;
  c.setpoints = {30, 80};
  c.per_setpoint = per_setpoint;
  std::stringstream csv;
  plants::generate_dataset(c, csv);
  return plants::read_dataset(csv, name);
}

const plants::Dataset& ib_data() {
  static const plants::Dataset d = make_ib_data(1, 80, "ib_tiny.csv");
  return d;
}

std::string ib_data_path() {
  static const std::string path = [] {
    const std::string p = std::string(FUZZYRL_BINARY_DIR) + "/ib_tiny.csv";
    plants::DatasetConfig c;
    c.plant = "ib";
    c.trajectories = 2;
    c.steps = 80;
    c.setpoints = {30, 80};
    c.per_setpoint = 1;
    std::ofstream out(p);
    plants::generate_dataset(c, out);
    return p;
  }();
  return path;
}

TEST(Fitness, PaperDefaults) {
  FitnessSetup s;
  s.plant = "cartpole";
  ResolvedSetup r = resolve(s);
  EXPECT_EQ(r.horizon, 500);
  EXPECT_DOUBLE_EQ(r.gamma, 0.994);
  EXPECT_EQ(r.n_states, 100);
  s.plant = "ib";
  r = resolve(s);
  EXPECT_EQ(r.horizon, 100);
  EXPECT_DOUBLE_EQ(r.gamma, 0.97);
  s.plant = "acrobot";
  EXPECT_THROW(resolve(s), std::invalid_argument);
}

TEST(Fitness, ModelFitnessIsTheMeanDiscountedReturn) {
  const auto model = random_model("cartpole");
  FitnessSetup setup = cart_setup(2, 40);
  auto engine = make_model_fitness_engine(setup, model);
  const auto pols = random_policies(policy::cartpole_spec(), 1);
  const FitnessResult r = run(*engine, pols)[0];

  // The same rollouts one state at a time, written out plainly.
  const std::vector<double> starts = reset_start_states("cartpole", 100, setup.seed, false);
  auto ws = model->make_workspace(1);
  double total = 0;
  int success = 0;
  for (int s = 0; s < 100; ++s) {
    std::vector<double> x(starts.begin() + 4 * s, starts.begin() + 4 * s + 4), nx(4);
    double disc = 1, ret = 0, a = 0, rew = 0;
    for (int t = 0; t < 40; ++t) {
      pols[0].evaluate(x, std::span<double>(&a, 1));
      model->step(*ws, 1, x.data(), &a, nx.data(), &rew);
      ret += disc * rew;
      disc *= 0.994;
      x = nx;
    }
    total += ret;
    success += model->in_goal(x.data()) ? 1 : 0;
  }
  EXPECT_NEAR(r.fitness, total / 100, 1e-3 * std::abs(total / 100));
  EXPECT_NEAR(r.success_rate, success / 100.0, 0.03);
  EXPECT_LT(r.fitness, 0.0);
  EXPECT_GE(r.fitness, -1.0 / (1 - 0.994));
  EXPECT_EQ(engine->evaluations(), 1U);
}

// failure_penalty (beyond the paper) prices each start state that does not end in the
// goal: F - penalty * (1 - success rate), on the model and on the real plant.
TEST(Fitness, FailurePenaltyIsChargedPerStateNotInTheGoalAtTheEnd) {
  const auto model = random_model("cartpole");
  const auto pols = random_policies(policy::cartpole_spec(), 3);
  FitnessSetup setup = cart_setup(2, 40);
  FitnessSetup priced = setup;
  priced.failure_penalty = 25.0;
  const auto plain = run(*make_model_fitness_engine(setup, model), pols);
  const auto charged = run(*make_model_fitness_engine(priced, model), pols);
  setup.real = priced.real = true;
  const auto real_plain = run(*make_fitness_engine(setup), pols);
  const auto real_charged = run(*make_fitness_engine(priced), pols);
  for (std::size_t i = 0; i < pols.size(); ++i) {
    EXPECT_EQ(charged[i].success_rate, plain[i].success_rate) << i;
    EXPECT_NEAR(charged[i].fitness, plain[i].fitness - 25.0 * (1.0 - plain[i].success_rate), 1e-9) << i;
    EXPECT_NEAR(real_charged[i].fitness, real_plain[i].fitness - 25.0 * (1.0 - real_plain[i].success_rate), 1e-9) << i;
  }
  // Random policies rarely end in the goal: the charge is not vacuous.
  EXPECT_LT(plain[0].success_rate, 1.0);
  FitnessSetup bad = cart_setup(2, 40);
  bad.failure_penalty = -1;
  EXPECT_THROW(resolve(bad), std::invalid_argument);
  bad.failure_penalty = 5;
  bad.plant = "ib";
  EXPECT_THROW(resolve(bad), std::invalid_argument);
}

TEST(Fitness, GoalShapingChargesEveryStepOutsideTheGoalAtMostItsWeight) {
  const auto model = random_model("cartpole");
  const auto pols = random_policies(policy::cartpole_spec(), 3);
  FitnessSetup setup = cart_setup(2, 40);
  FitnessSetup shaped = setup;
  shaped.goal_shaping = 2.0;
  for (const bool real : {false, true}) {
    setup.real = shaped.real = real;
    auto plain_engine = real ? make_fitness_engine(setup) : make_model_fitness_engine(setup, model);
    auto shaped_engine = real ? make_fitness_engine(shaped) : make_model_fitness_engine(shaped, model);
    const auto plain = run(*plain_engine, pols);
    const auto charged = run(*shaped_engine, pols);
    for (std::size_t i = 0; i < pols.size(); ++i) {
      EXPECT_EQ(charged[i].success_rate, plain[i].success_rate) << i;
      // Every step outside the goal costs -1 in the paper's F and at most the weight
      // more here: 0 < extra cost <= 2 x the paper's penalty.
      const double extra = plain[i].fitness - charged[i].fitness;
      EXPECT_GT(extra, 0.0) << i << (real ? " real" : " model");
      EXPECT_LE(extra, 2.0 * -plain[i].fitness + 1e-9) << i << (real ? " real" : " model");
    }
    // The per-rollout returns stay the paper's: they average to the unshaped F.
    const std::span<const double> returns = shaped_engine->rollout_returns();
    const auto n = static_cast<std::size_t>(setup.n_states);
    ASSERT_EQ(returns.size(), pols.size() * n);
    for (std::size_t i = 0; i < pols.size(); ++i) {
      double sum = 0;
      for (std::size_t s = 0; s < n; ++s) sum += returns[i * n + s];
      EXPECT_NEAR(sum / static_cast<double>(n), plain[i].fitness, 1e-9) << i;
    }
  }
  FitnessSetup bad = cart_setup(2, 40);
  bad.goal_shaping = -0.5;
  EXPECT_THROW(resolve(bad), std::invalid_argument);
  bad.goal_shaping = 1;
  bad.plant = "ib";
  EXPECT_THROW(resolve(bad), std::invalid_argument);
}

TEST(Fitness, ResultsDoNotDependOnThreadsOrBatch) {
  const auto model = random_model("cartpole");
  const auto pols = random_policies(policy::cartpole_spec(), 7);
  auto one = make_model_fitness_engine(cart_setup(1), model);
  auto three = make_model_fitness_engine(cart_setup(3), model);
  const auto a = run(*one, pols);
  const auto b = run(*three, pols);
  for (std::size_t i = 0; i < pols.size(); ++i) {
    EXPECT_EQ(a[i].fitness, b[i].fitness) << i;
    EXPECT_EQ(a[i].success_rate, b[i].success_rate) << i;
    // The same policy alone in a batch gives the same F.
    const auto alone = run(*three, std::vector<policy::CompiledPolicy>{pols[i]});
    EXPECT_EQ(alone[0].fitness, a[i].fitness) << i;
  }
  // Different policies really differ (the test would be vacuous otherwise).
  std::set<double> distinct;
  for (const auto& r : a) distinct.insert(r.fitness);
  EXPECT_GT(distinct.size(), 3U);
  EXPECT_EQ(three->evaluations(), 7U + 7U);
}

TEST(Fitness, TrainAndTestStatesDiffer) {
  const std::vector<double> train = reset_start_states("cartpole", 100, 1, false);
  const std::vector<double> test = reset_start_states("cartpole", 100, 1, true);
  EXPECT_EQ(train, reset_start_states("cartpole", 100, 1, false));
  EXPECT_NE(train, test);
  for (int i = 0; i < 100; ++i) {
    EXPECT_LE(std::abs(train[4 * i]), M_PI);
    EXPECT_EQ(train[4 * i + 1], 0.0);
    EXPECT_LE(std::abs(train[4 * i + 2]), 0.5);
    EXPECT_EQ(train[4 * i + 3], 0.0);
  }
  const auto tr = ib_start_rows(ib_data(), 40, 1, false);
  const auto te = ib_start_rows(ib_data(), 40, 1, true);
  std::set<std::size_t> all(tr.begin(), tr.end());
  for (std::size_t r : te) EXPECT_EQ(all.count(r), 0U) << "row " << r << " is in both sets";
  for (std::size_t r : tr) EXPECT_GE(ib_data().at(r, ib_data().column("step")), 29.0);
  EXPECT_THROW(ib_start_rows(ib_data(), 1000, 1, false), std::runtime_error);
}

TEST(Fitness, IbResetStartsAreTrajectoryBeginnings) {
  const plants::Dataset d = make_ib_data(4, 40, "ib_starts.csv");  // 8 trajectories
  const int step = d.column("step");
  EXPECT_EQ(ib_start_rows(d, 10, 3, false), ib_start_rows(d, 10, 3, false, IbStarts::kWindow));

  const auto tr = ib_start_rows(d, 4, 3, false, IbStarts::kReset);
  const auto te = ib_start_rows(d, 4, 3, true, IbStarts::kReset);
  ASSERT_EQ(tr.size(), 4U);
  std::set<std::size_t> train(tr.begin(), tr.end());
  EXPECT_EQ(train.size(), 4U);
  for (std::size_t r : tr) EXPECT_EQ(d.at(r, step), 0.0) << "row " << r;
  for (std::size_t r : te) {
    EXPECT_EQ(d.at(r, step), 0.0) << "row " << r;
    EXPECT_EQ(train.count(r), 0U) << "row " << r << " is in both sets";
  }
  // Mixed: the reset half first (3 of 5), then rows with a full window.
  const auto mixed = ib_start_rows(d, 5, 3, false, IbStarts::kMixed);
  ASSERT_EQ(mixed.size(), 5U);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(d.at(mixed[i], step), 0.0);
  for (std::size_t i = 3; i < 5; ++i) EXPECT_GE(d.at(mixed[i], step), 29.0);

  EXPECT_THROW(ib_start_rows(d, 5, 3, false, IbStarts::kReset), std::runtime_error);  // 8 trajectories < 2 x 5
  EXPECT_THROW(ib_start_rows(d, 2, 3, false, IbStarts::kLive), std::invalid_argument);  // the plant's resets, no rows
  // The names read back as the kinds; anything else is refused naming what is accepted.
  for (IbStarts k : {IbStarts::kWindow, IbStarts::kReset, IbStarts::kMixed, IbStarts::kLive}) {
    EXPECT_EQ(parse_ib_starts(ib_starts_name(k)), k);
  }
  try {
    parse_ib_starts("resets");
    ADD_FAILURE() << "resets was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("window, reset, mixed, live"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_state_set(state_set_name(StateSet::kTest)), StateSet::kTest);
  EXPECT_THROW(parse_state_set("tests"), std::invalid_argument);
}

// "live" IB starts: the benchmark's own reset at the live setpoint, no data set. Every
// lag of a start's window is its first observation (as the controller pads a new
// episode); train and test are different draws; the full state the real engine
// restarts from reads back unchanged.
TEST(Fitness, IbLiveStartsAreThePlantsResetsAtTheSetpoint) {
  const IbLiveStarts tr = ib_live_starts(50, 4, 3, false);
  const IbLiveStarts te = ib_live_starts(50, 4, 3, true);
  ASSERT_EQ(tr.windows.size(), 4U * 180);
  ASSERT_EQ(tr.seeds.size(), 4U);
  const auto plant = plants::make_plant("ib");
  ASSERT_EQ(tr.full_size, plant->full_state_size());
  for (std::size_t i = 0; i < 4; ++i) {
    const double* w = &tr.windows[i * 180];
    EXPECT_EQ(w[0], 50.0);  // v
    EXPECT_EQ(w[1], 50.0);  // g
    EXPECT_EQ(w[2], 50.0);  // h
    EXPECT_EQ(w[3], 50.0);  // p
    for (std::size_t k = 1; k < 30; ++k) {
      for (std::size_t j = 0; j < 6; ++j) ASSERT_EQ(w[6 * k + j], w[j]) << "start " << i << " lag " << k;
    }
    EXPECT_EQ(std::count(te.seeds.begin(), te.seeds.end(), tr.seeds[i]), 0) << "seed of start " << i << " is in both sets";
    // The reset's observation, from the plant reset with the start's seed.
    auto state = plant->make_state();
    plant->reset(*state, tr.seeds[i]);
    std::vector<double> obs(6);
    plant->observe(*state, obs);
    for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(w[j], obs[j]) << "start " << i << " variable " << j;
  }
  EXPECT_EQ(ib_live_starts(30, 1, 3, false).windows[3], 30.0);  // p: the setpoint asked for
  EXPECT_EQ(ib_live_starts(50, 4, 3, false).windows, tr.windows);  // seeded

  // Both engines take them without a data set; a bad setpoint is refused.
  FitnessSetup setup;
  setup.plant = "ib";
  setup.ib_starts = IbStarts::kLive;
  setup.n_states = 3;
  setup.horizon = 1;
  setup.gamma = 1;
  setup.threads = 1;
  const auto pols = random_policies(policy::ib_spec(), 2);
  auto model_engine = make_model_fitness_engine(setup, random_model("ib"));
  for (const FitnessResult& r : run(*model_engine, pols)) EXPECT_TRUE(std::isfinite(r.fitness));
  setup.real = true;
  setup.states = StateSet::kTest;
  auto real_engine = make_fitness_engine(setup);
  for (const FitnessResult& r : run(*real_engine, pols)) EXPECT_TRUE(std::isfinite(r.fitness));
  // The full state is a restart point: set and read back, it is unchanged.
  const IbLiveStarts starts = ib_live_starts(50, 3, 1, true);
  for (std::size_t i = 0; i < 3; ++i) {
    auto state = plant->make_state();
    const std::span<const double> full(&starts.full[i * starts.full_size], starts.full_size);
    plant->set_full_state(*state, full, 99);
    std::vector<double> back(starts.full_size);
    plant->get_full_state(*state, back);
    EXPECT_EQ(back, std::vector<double>(full.begin(), full.end())) << "start " << i;
  }
  setup.ib_setpoint = 120;
  EXPECT_THROW(make_fitness_engine(setup), std::invalid_argument);
}

// Floors (FitnessEngine::evaluate): a policy is stopped only when it certainly cannot
// beat its floor, and every policy that is not stopped gets exactly its full F. Run on
// a model whose support absorbs rollouts, with the failure penalty and goal shaping
// on, so every term of the engine's ceiling is exercised. With 130 start states (three
// blocks of 44) a floor of half of F is out of reach of any one block alone: the later
// blocks must answer to what is left of it after the earlier ones.
TEST(Fitness, FloorsStopOnlyPoliciesThatCannotBeatThem) {
  for (const auto& [support, n_states] : {std::pair{0.0, 50}, std::pair{0.6, 50}, std::pair{0.6, 130}}) {
    SCOPED_TRACE((support > 0 ? "absorbing support, " : "no support, ") + std::to_string(n_states) + " states");
    const auto model = random_model("cartpole", support);
    const auto pols = random_policies(policy::cartpole_spec(), 12);
    FitnessSetup setup = cart_setup(2, 120);
    setup.n_states = n_states;
    setup.failure_penalty = 3;
    setup.goal_shaping = 0.5;
    auto engine = make_model_fitness_engine(setup, model);
    const auto full = run(*engine, pols);
    std::vector<const policy::CompiledPolicy*> ptrs;
    for (const auto& p : pols) ptrs.push_back(&p);
    // Just below F (the policy beats it: must run to the end) and well above F.
    std::vector<double> below, above;
    for (const FitnessResult& r : full) {
      ASSERT_LT(r.fitness, -10.0);  // these random policies mostly miss the goal
      below.push_back(r.fitness - 1e-6);
      above.push_back(0.5 * r.fitness);
    }
    std::vector<FitnessResult> out(pols.size());
    engine->evaluate(ptrs, out, below);
    for (std::size_t i = 0; i < pols.size(); ++i) {
      EXPECT_FALSE(out[i].pruned) << "policy " << i;
      EXPECT_EQ(out[i].fitness, full[i].fitness) << "policy " << i;
      EXPECT_EQ(out[i].success_rate, full[i].success_rate) << "policy " << i;
    }
    EXPECT_EQ(engine->pruned_evaluations(), 0U);
    engine->evaluate(ptrs, out, above);
    for (std::size_t i = 0; i < pols.size(); ++i) {
      EXPECT_TRUE(out[i].pruned) << "policy " << i;
      EXPECT_EQ(out[i].fitness, -std::numeric_limits<double>::infinity());
    }
    EXPECT_EQ(engine->pruned_evaluations(), pols.size());
    // Mixed in one batch: each policy answers to its own floor.
    std::vector<double> mixed(pols.size());
    for (std::size_t i = 0; i < pols.size(); ++i) mixed[i] = i % 2 == 0 ? below[i] : above[i];
    engine->evaluate(ptrs, out, mixed);
    for (std::size_t i = 0; i < pols.size(); ++i) {
      EXPECT_EQ(out[i].pruned, i % 2 == 1) << "policy " << i;
      if (i % 2 == 0) {
        EXPECT_EQ(out[i].fitness, full[i].fitness) << "policy " << i;
      }
    }
    EXPECT_THROW(engine->evaluate(ptrs, out, std::vector<double>(3, 0.0)), std::invalid_argument);
  }
}

TEST(Fitness, RealEnginesAndTheIbScoreEveryPolicyInFull) {
  const auto pols = random_policies(policy::cartpole_spec(), 2);
  FitnessSetup setup = cart_setup(2, 50);
  setup.n_states = 10;
  setup.real = true;
  auto engine = make_fitness_engine(setup);
  const auto full = run(*engine, pols);
  std::vector<const policy::CompiledPolicy*> ptrs{&pols[0], &pols[1]};
  std::vector<FitnessResult> out(2);
  engine->evaluate(ptrs, out, std::vector<double>{0.0, 0.0});  // floors no policy can beat
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_FALSE(out[i].pruned);
    EXPECT_EQ(out[i].fitness, full[i].fitness);
  }
}

// What the floors are for: a swarm that passes its personal bests as floors moves
// exactly as one that scores every position in full, with fewer rollout steps: with
// one block of start states per policy and with two.
TEST(Fitness, ASwarmWithFloorsMovesExactlyAsWithout) {
  for (const int n_states : {20, 100}) {
    SCOPED_TRACE(std::to_string(n_states) + " states");
    const auto model = random_model("cartpole", 0.6);
    const policy::PlantSpec& spec = policy::cartpole_spec();
    FitnessSetup setup = cart_setup(2, 100);
    setup.n_states = n_states;
    setup.failure_penalty = 3;
    PsoBounds box{{-3, -3, -3, -3, 0.2, 0.2, 0.2, 0.2, -1, 0.1}, {3, 3, 3, 3, 3, 3, 3, 3, 1, 10}};
    // One rule over the four inputs: centres, widths, output, alpha.
    const auto decode = [&spec](std::span<const double> x) {
      policy::Policy p;
      p.plant = "cartpole";
      policy::RuleBase base;
      base.action = "force";
      base.alpha = x[9];
      policy::Rule rule;
      rule.output = x[8];
      for (std::size_t d = 0; d < 4; ++d) rule.dims.push_back({spec.inputs[d], x[d], x[4 + d]});
      base.rules = {rule, rule};
      base.rules[1].output = -x[8];
      for (auto& dim : base.rules[1].dims) dim.center = -dim.center;
      p.rule_bases.push_back(base);
      return policy::CompiledPolicy::compile(p, spec);
    };
    const auto search = [&](bool floors, std::uint64_t& pruned) {
      auto engine = make_model_fitness_engine(setup, model);
      const PsoBatchFitness fitness = [&](std::span<const double> x, std::span<double> f) {
        std::vector<policy::CompiledPolicy> compiled;
        std::vector<const policy::CompiledPolicy*> ptrs;
        for (std::size_t i = 0; i < f.size(); ++i) compiled.push_back(decode(x.subspan(i * 10, 10)));
        for (const auto& c : compiled) ptrs.push_back(&c);
        std::vector<FitnessResult> r(f.size());
        engine->evaluate(ptrs, r, floors ? std::vector<double>(f.begin(), f.end()) : std::vector<double>{});
        for (std::size_t i = 0; i < f.size(); ++i) f[i] = r[i].fitness;
      };
      PsoConfig pso;
      pso.particles = 12;
      pso.max_iterations = 15;
      pso.seed = 5;
      const PsoResult result = pso_maximize(box, fitness, pso);
      pruned = engine->pruned_evaluations();
      return result;
    };
    std::uint64_t pruned_with = 0, pruned_without = 0;
    const PsoResult with = search(true, pruned_with);
    const PsoResult without = search(false, pruned_without);
    EXPECT_EQ(with.best_position, without.best_position);
    EXPECT_EQ(with.best_fitness, without.best_fitness);
    ASSERT_EQ(with.curve.size(), without.curve.size());
    for (std::size_t k = 0; k < with.curve.size(); ++k) EXPECT_EQ(with.curve[k].best, without.curve[k].best) << k;
    EXPECT_GT(pruned_with, 0U);
    EXPECT_EQ(pruned_without, 0U);
  }
}

// Counted in every thread, with malloc too (outside sanitizer builds), so Eigen's heap
// use would show (tests/support/alloc_guard.hpp).
TEST(Fitness, NoAllocationInTheRolloutLoop) {
  using test_support::AllocationGuard;
  for (const std::string plant : {"cartpole", "ib"}) {
    const auto model = random_model(plant, plant == "cartpole" ? 2.0 : 0.0);
    const auto pols = random_policies(plant == "cartpole" ? policy::cartpole_spec() : policy::ib_spec(), 3);
    FitnessSetup short_setup = cart_setup(2, 10);
    FitnessSetup long_setup = cart_setup(2, 200);
    if (plant == "ib") {
      for (FitnessSetup* s : {&short_setup, &long_setup}) {
        s->plant = "ib";
        s->data_path = ib_data_path();
        s->n_states = 10;
      }
    }
    auto shorter = make_model_fitness_engine(short_setup, model);
    auto longer = make_model_fitness_engine(long_setup, model);
    run(*shorter, pols);  // warm-up: workspaces reach their size
    run(*longer, pols);
    std::vector<const policy::CompiledPolicy*> ptrs{&pols[0], &pols[1], &pols[2]};
    std::vector<FitnessResult> out(3);
    const AllocationGuard guard;
    const long a0 = guard.allocations();
    shorter->evaluate(ptrs, out);
    const long a1 = guard.allocations();
    longer->evaluate(ptrs, out);
    const long a2 = guard.allocations();
    // 20x the steps, the same allocations: none happen per step.
    EXPECT_EQ(a2 - a1, a1 - a0) << plant;
  }
  if (test_support::counts_malloc()) {
    // The counter sees the C allocator (what Eigen uses), not only operator new.
    const AllocationGuard guard;
    Eigen::MatrixXf m(64, 64);
    m.setZero();
    EXPECT_GT(guard.allocations(), 0);
  }
}

// Every policy's F is the same bit for bit whatever the batch around it: alone, in
// another order, beside other policies, with or without floors (when not pruned).
TEST(Fitness, ResultsDoNotDependOnBatchCompositionOrFloors) {
  const auto model = random_model("cartpole", 2.0);
  const auto pols = random_policies(policy::cartpole_spec(), 12);
  FitnessSetup setup = cart_setup(2, 120);
  setup.n_states = 37;  // tasks and tiles end mid-policy
  auto engine = make_model_fitness_engine(setup, model);
  const auto base = run(*engine, pols);
  std::vector<policy::CompiledPolicy> reversed(pols.rbegin(), pols.rend());
  const auto rev = run(*engine, reversed);
  std::vector<policy::CompiledPolicy> odd;
  for (std::size_t i = 1; i < pols.size(); i += 2) odd.push_back(pols[i]);
  const auto some = run(*engine, odd);
  for (std::size_t i = 0; i < pols.size(); ++i) {
    EXPECT_EQ(rev[pols.size() - 1 - i].fitness, base[i].fitness) << i;
    if (i % 2 == 1) {
      EXPECT_EQ(some[i / 2].fitness, base[i].fitness) << i;
    }
  }
  // Floors at the median: the policies above it are scored exactly as without.
  std::vector<double> sorted;
  for (const auto& r : base) sorted.push_back(r.fitness);
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& p : pols) ptrs.push_back(&p);
  std::vector<FitnessResult> floored(pols.size());
  const std::vector<double> floors(pols.size(), median);
  engine->evaluate(ptrs, floored, floors);
  int pruned = 0;
  for (std::size_t i = 0; i < pols.size(); ++i) {
    if (floored[i].pruned) {
      ++pruned;
      EXPECT_LE(base[i].fitness, median) << i;
    } else {
      EXPECT_EQ(floored[i].fitness, base[i].fitness) << i;
    }
  }
  EXPECT_GT(pruned, 0);
  // Different policies really differ (the test would be vacuous otherwise).
  std::set<double> distinct;
  for (const auto& r : base) distinct.insert(r.fitness);
  EXPECT_GT(distinct.size(), 6U);
}

TEST(Fitness, RealCartpoleMatchesThePlantLibrary) {
  FitnessSetup setup = cart_setup(2, 30);
  setup.real = true;
  auto engine = make_fitness_engine(setup);
  const auto pols = random_policies(policy::cartpole_spec(), 2);
  const auto r = run(*engine, pols);
  // One state by hand through the plant.
  const auto plant = plants::make_plant("cartpole");
  const std::vector<double> starts = reset_start_states("cartpole", 100, 1, false);
  double total = 0;
  int success = 0;
  auto state = plant->make_state();
  for (int s = 0; s < 100; ++s) {
    plant->set_full_state(*state, std::span<const double>(&starts[4 * s], 4), 0);
    std::vector<double> obs(starts.begin() + 4 * s, starts.begin() + 4 * s + 4);
    double a = 0, disc = 1, ret = 0;
    for (int t = 0; t < 30; ++t) {
      pols[1].evaluate(obs, std::span<double>(&a, 1));
      ret += disc * plant->step(*state, std::span<const double>(&a, 1), obs).reward;
      disc *= 0.994;
    }
    total += ret;
    success += std::abs(obs[0]) < 0.5 && std::abs(obs[2]) < 0.5 ? 1 : 0;
  }
  EXPECT_DOUBLE_EQ(r[1].fitness, total / 100);
  EXPECT_DOUBLE_EQ(r[1].success_rate, success / 100.0);
}

// A policy whose action is not finite used to score F = 0 with 100 % success on the
// real cart-pole (the plant refused every step, the engine counted reward 0 and the
// zeroed observation as the goal). Validation no longer lets such a policy through, so
// the policy here is one that validated, with its alpha made NaN in its compiled bytes.
TEST(Fitness, ANonFiniteActionIsAFailureNeverASuccess) {
  const policy::PlantSpec& spec = policy::cartpole_spec();
  policy::Policy p;
  p.plant = "cartpole";
  p.rule_bases.push_back(policy::RuleBase{"force", 0.123456789, {policy::Rule{{}, 0.5}}});
  std::vector<unsigned char> bytes;
  policy::CompiledPolicy::compile(p, spec).append_bytes(bytes);
  const double alpha = 0.123456789;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto at = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const unsigned char*>(&alpha),
                        reinterpret_cast<const unsigned char*>(&alpha) + sizeof alpha);
  ASSERT_NE(at, bytes.end());
  std::memcpy(&*at, &nan, sizeof nan);
  const unsigned char* cursor = bytes.data();
  const policy::CompiledPolicy broken = policy::CompiledPolicy::from_bytes(&cursor, bytes.data() + bytes.size());
  double action = 0;
  broken.evaluate(std::vector<double>(4, 0.0), std::span<double>(&action, 1));
  ASSERT_TRUE(std::isnan(action));

  FitnessSetup setup = cart_setup(1, 30);
  setup.real = true;
  auto engine = make_fitness_engine(setup);
  const policy::CompiledPolicy* ptr = &broken;
  FitnessResult r;
  engine->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&r, 1));
  double worst = 0, disc = 1;
  for (int t = 0; t < 30; ++t, disc *= 0.994) worst -= disc;
  EXPECT_DOUBLE_EQ(r.fitness, worst) << "every step pays the worst reward";
  EXPECT_EQ(r.success_rate, 0.0);
  // The model engine: the NaN action makes the predicted state NaN, which is never in
  // the goal, so every step pays -1 there too (with and without a data support box).
  for (const double support : {0.0, 5.0}) {
    auto model_engine = make_model_fitness_engine(cart_setup(1, 30), random_model("cartpole", support));
    FitnessResult m;
    model_engine->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&m, 1));
    EXPECT_DOUBLE_EQ(m.fitness, worst) << "support " << support;
    EXPECT_EQ(m.success_rate, 0.0) << "support " << support;
  }
}

TEST(Fitness, IbModelAndRealEnginesRun) {
  FitnessSetup setup;
  setup.plant = "ib";
  setup.data_path = ib_data_path();
  setup.n_states = 20;
  setup.horizon = 15;
  setup.threads = 2;
  auto model_engine = make_model_fitness_engine(setup, random_model("ib"));
  setup.real = true;
  auto real1 = make_fitness_engine(setup);
  setup.threads = 1;
  auto real2 = make_fitness_engine(setup);
  const auto pols = random_policies(policy::ib_spec(), 3);
  const auto m = run(*model_engine, pols);
  const auto r1 = run(*real1, pols);
  const auto r2 = run(*real2, pols);
  for (std::size_t i = 0; i < pols.size(); ++i) {
    EXPECT_TRUE(std::isfinite(m[i].fitness));
    EXPECT_LT(r1[i].fitness, 0.0);  // cost is positive in the benchmark
    EXPECT_EQ(r1[i].fitness, r2[i].fitness);
    EXPECT_EQ(r1[i].success_rate, 0.0);
  }
  // IB needs a data set for its start states.
  setup.data_path.clear();
  EXPECT_THROW(make_fitness_engine(setup), std::invalid_argument);
}

TEST(Fitness, ActionSequencesMatchAStepByStepRollout) {
  const auto model = random_model("ib");
  std::vector<double> start(180);
  ib_window(ib_data(), 50, 0, start.data());
  const int n = 4, h = 12;
  std::vector<double> actions(static_cast<std::size_t>(n * h * 3));
  for (std::size_t i = 0; i < actions.size(); ++i) actions[i] = std::sin(0.7 * static_cast<double>(i));
  std::vector<double> returns(n);
  ActionSequenceEvaluator ev(model, 8, h, 0.97);
  ev.evaluate(start, actions, returns);
  auto ws = model->make_workspace(1);
  for (int i = 0; i < n; ++i) {
    std::vector<double> x = start, nx(180);
    double ret = 0, disc = 1, rew = 0;
    for (int k = 0; k < h; ++k) {
      model->step(*ws, 1, x.data(), &actions[static_cast<std::size_t>((i * h + k) * 3)], nx.data(), &rew);
      ret += disc * rew;
      disc *= 0.97;
      x = nx;
    }
    EXPECT_NEAR(returns[static_cast<std::size_t>(i)], ret, 1e-4 * std::abs(ret));
  }
  // Different sequences give different returns.
  EXPECT_NE(returns[0], returns[1]);
  std::vector<double> wrong(5);
  EXPECT_THROW(ev.evaluate(start, wrong, returns), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
