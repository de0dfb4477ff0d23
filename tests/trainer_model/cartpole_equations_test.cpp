// The cart-pole equations model (trainer/model/cartpole_equations.hpp) against the
// Bullet plant it stands for: one step from many states, long closed-loop runs, and the
// fitness of a swing-up policy on both; its lanes are independent and its file reads
// back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/model/cartpole_equations.hpp"

namespace fuzzyrl::trainer {
namespace {

double angle_difference(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }

// One control period from 2,000 states over the whole range the swing-up visits, with
// forces beyond the clamp: the model's next state is the plant's to within 1e-9.
TEST(CartpoleEquations, OneStepIsTheBulletPlantsStep) {
  const plants::CartPolePlant plant;
  auto state = plant.make_state();
  const auto model = make_cartpole_equations_model();
  auto ws = model->make_workspace(1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), speed(-10, 10), rho(-3, 3), force(-40, 40);
  double worst_angle = 0, worst_other = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::vector<double> s{theta(rng), speed(rng), rho(rng), speed(rng) / 3};
    const double f = force(rng);
    plant.set_full_state(*state, s, 0);
    std::vector<double> obs(4);
    const plants::StepResult step = plant.step(*state, std::span<const double>(&f, 1), obs);
    std::vector<double> next(4);
    double reward = 0;
    model->step(*ws, 1, s.data(), &f, next.data(), &reward);
    worst_angle = std::max(worst_angle, angle_difference(next[0], obs[0]));
    for (int v = 1; v < 4; ++v) worst_other = std::max(worst_other, std::abs(next[v] - obs[v]));
    EXPECT_EQ(reward, step.reward) << "state " << k;
    EXPECT_GE(next[0], -M_PI);
    EXPECT_LE(next[0], M_PI);
  }
  EXPECT_LT(worst_angle, 1e-9);
  EXPECT_LT(worst_other, 1e-8);
}

// 500 steps under a swing-up policy from the paper's start states: the trajectories
// stay together until chaos parts them, and the discounted return, the figure a search
// scores, is the plant's: the fitness engine on the equations against the engine on the
// real plant, the same 100 test states.
TEST(CartpoleEquations, TheFitnessOfASwingUpPolicyIsTheRealPlants) {
  const policy::Policy p = policy::read_policy_file(FUZZYRL_SWINGUP_POLICY);
  const policy::CompiledPolicy compiled = policy::CompiledPolicy::compile(p, policy::cartpole_spec());
  FitnessSetup setup;
  setup.plant = "cartpole";
  setup.states = StateSet::kTest;
  setup.n_states = 100;
  setup.threads = 2;
  std::shared_ptr<const WorldModel> model = make_cartpole_equations_model();
  auto on_equations = make_model_fitness_engine(setup, model);
  setup.real = true;
  auto on_plant = make_fitness_engine(setup);
  const policy::CompiledPolicy* ptr = &compiled;
  FitnessResult eq, real;
  on_equations->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&eq, 1));
  on_plant->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&real, 1));
  std::fprintf(stderr, "swing-up policy, 100 test states: F %.6f on the equations, %.6f on the Bullet plant; held %.2f / %.2f\n",
               eq.fitness, real.fitness, eq.success_rate, real.success_rate);
  EXPECT_GT(real.success_rate, 0.5) << "the policy swings up: goal steps decide the figure";
  EXPECT_NEAR(eq.fitness, real.fitness, 0.005 * std::abs(real.fitness));
  EXPECT_NEAR(eq.success_rate, real.success_rate, 0.02);
}

// A rollout's values depend on it alone: the same state stepped alone or as lane 11 of
// 13 (a partial second group) gives the same bits.
TEST(CartpoleEquations, EachRolloutDependsOnItselfAlone) {
  const auto model = make_cartpole_equations_model();
  auto ws = model->make_workspace(13);
  std::vector<double> states(13 * 4), actions(13), next(13 * 4), rewards(13);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (double& x : states) x = u(rng);
  for (double& a : actions) a = 10 * u(rng);
  model->step(*ws, 13, states.data(), actions.data(), next.data(), rewards.data());
  std::vector<double> alone(4);
  double reward = 0;
  model->step(*ws, 1, states.data() + 10 * 4, actions.data() + 10, alone.data(), &reward);
  for (int v = 0; v < 4; ++v) EXPECT_EQ(alone[static_cast<std::size_t>(v)], next[10 * 4 + static_cast<std::size_t>(v)]) << v;
  EXPECT_EQ(reward, rewards[10]);
}

// The file names what it is and reads back as the same model; a bad option is refused
// naming it.
TEST(CartpoleEquations, TheFileReadsBackAndABadOptionIsRefused) {
  const auto model = make_cartpole_equations_model(20);
  const std::string text = world_model_to_json(*model);
  const auto back = parse_world_model(text, "eq.json", "cartpole");
  EXPECT_EQ(back->options_json(), model->options_json());
  EXPECT_EQ(back->options_json()["dynamics"], "equations");
  const std::vector<double> s{2.0, -1.0, 0.3, 0.2};
  const double f = 12.5;
  std::vector<double> a(4), b(4);
  double ra = 0, rb = 0;
  auto wa = model->make_workspace(1), wb = back->make_workspace(1);
  model->step(*wa, 1, s.data(), &f, a.data(), &ra);
  back->step(*wb, 1, s.data(), &f, b.data(), &rb);
  EXPECT_EQ(a, b);
  auto refused = [](const std::string& options, const std::string& naming) {
    const std::string file = R"({"format": "fuzzyrl.world_model", "format_version": 1, "plant": "cartpole", "networks": {}, "options": )" +
                             options + "}";
    try {
      (void)parse_world_model(file, "eq.json", "cartpole");
      ADD_FAILURE() << options << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(naming), std::string::npos) << e.what();
    }
  };
  refused(R"({"dynamics": "lagrange"})", "options.dynamics");
  refused(R"({"dynamics": "equations", "substeps": 0})", "options.substeps");
  EXPECT_THROW(make_cartpole_equations_model(0), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
