// The particle swarm on functions whose optimum is known: it converges, stays in
// the box, reproduces its seed whatever the evaluation order, honours its budgets.
#include "trainer/pso/pso.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace fuzzyrl::trainer {
namespace {

PsoBounds box(std::size_t dim, double lo, double hi) {
  return PsoBounds{std::vector<double>(dim, lo), std::vector<double>(dim, hi)};
}

// Negated sphere centred at `shift` (maximum 0 there).
PsoBatchFitness sphere(std::size_t dim, double shift) {
  return [dim, shift](std::span<const double> x, std::span<double> f) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      double sum = 0.0;
      for (std::size_t d = 0; d < dim; ++d) sum += (x[i * dim + d] - shift) * (x[i * dim + d] - shift);
      f[i] = -sum;
    }
  };
}

// Negated Rastrigin: many local optima, global maximum 0 at the origin.
PsoBatchFitness rastrigin(std::size_t dim) {
  return [dim](std::span<const double> x, std::span<double> f) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      double sum = 10.0 * static_cast<double>(dim);
      for (std::size_t d = 0; d < dim; ++d) {
        const double xd = x[i * dim + d];
        sum += xd * xd - 10.0 * std::cos(2.0 * std::numbers::pi * xd);
      }
      f[i] = -sum;
    }
  };
}

TEST(PsoTest, ConvergesOnSphereWithBothTopologies) {
  for (const PsoTopology topology : {PsoTopology::kRing, PsoTopology::kStar}) {
    PsoConfig config;
    config.particles = 30;
    config.max_iterations = 300;
    config.topology = topology;
    const PsoResult r = pso_maximize(box(10, -5.0, 5.0), sphere(10, 1.5), config);
    EXPECT_GT(r.best_fitness, -1e-6) << topology_name(topology);
    for (const double xd : r.best_position) EXPECT_NEAR(xd, 1.5, 1e-3);
    EXPECT_EQ(r.evaluations, 30u * 300u);
    EXPECT_EQ(r.stop, PsoStop::kIterations);
  }
}

TEST(PsoTest, FindsGoodRegionOfRastrigin) {
  PsoConfig config;
  config.particles = 40;
  config.max_iterations = 400;
  config.seed = 7;
  const PsoResult r = pso_maximize(box(4, -5.12, 5.12), rastrigin(4), config);
  // A random point scores about -70 on average; the nearest non-global optima
  // are at -1, -2, ...; a working swarm ends within a few local optima of 0.
  EXPECT_GT(r.best_fitness, -4.0);
}

TEST(PsoTest, BestCurveIsMonotoneAndCountsEvaluations) {
  PsoConfig config;
  config.particles = 10;
  config.max_iterations = 50;
  const PsoResult r = pso_maximize(box(3, -1.0, 1.0), rastrigin(3), config);
  ASSERT_EQ(r.curve.size(), 50u);
  for (std::size_t k = 1; k < r.curve.size(); ++k) {
    EXPECT_GE(r.curve[k].best, r.curve[k - 1].best);
    EXPECT_EQ(r.curve[k].evaluations, 10u * (k + 1));
  }
  EXPECT_EQ(r.curve.back().best, r.best_fitness);
}

TEST(PsoTest, SameSeedSameRunDifferentSeedDifferentRun) {
  PsoConfig config;
  config.particles = 12;
  config.max_iterations = 40;
  config.seed = 42;
  const auto bounds = box(5, -3.0, 3.0);
  const PsoResult a = pso_maximize(bounds, rastrigin(5), config);
  // The same function evaluated back to front (as a multi-threaded engine might
  // fill its output in any order) gives the same run bit for bit.
  const auto reversed = [](std::span<const double> x, std::span<double> f) {
    const std::size_t dim = 5;
    for (std::size_t i = f.size(); i-- > 0;) {
      double sum = 50.0;
      for (std::size_t d = 0; d < dim; ++d) {
        const double xd = x[i * dim + d];
        sum += xd * xd - 10.0 * std::cos(2.0 * std::numbers::pi * xd);
      }
      f[i] = -sum;
    }
  };
  const PsoResult b = pso_maximize(bounds, reversed, config);
  EXPECT_EQ(a.best_position, b.best_position);
  EXPECT_EQ(a.best_fitness, b.best_fitness);
  config.seed = 43;
  const PsoResult c = pso_maximize(bounds, rastrigin(5), config);
  EXPECT_NE(a.best_position, c.best_position);
}

TEST(PsoTest, AKeptSwarmContinuesBitForBit) {
  PsoConfig config;
  config.particles = 12;
  config.seed = 5;
  config.max_iterations = 30;
  const PsoResult whole = pso_maximize(box(6, -5.0, 5.0), rastrigin(6), config);
  // The same 30 iterations as calls of 10, 5 and 15 through one kept swarm.
  PsoSwarmState state;
  EXPECT_TRUE(state.empty());
  std::vector<double> curve;
  PsoResult part;
  for (const std::size_t k : {10u, 5u, 15u}) {
    config.max_iterations = k;
    if (!state.empty()) config.seed = 99;  // ignored once the swarm exists
    part = pso_maximize(box(6, -5.0, 5.0), rastrigin(6), config, {}, &state);
    EXPECT_EQ(part.evaluations, 12u * k);
    for (const PsoCurvePoint& p : part.curve) curve.push_back(p.best);
  }
  EXPECT_EQ(state.iterations(), 30u);
  ASSERT_EQ(curve.size(), whole.curve.size());
  for (std::size_t i = 0; i < curve.size(); ++i) EXPECT_EQ(curve[i], whole.curve[i].best) << "iteration " << i + 1;
  EXPECT_EQ(part.best_position, whole.best_position);
  EXPECT_EQ(part.best_fitness, whole.best_fitness);

  // A swarm of another size is refused.
  config.particles = 13;
  EXPECT_THROW(pso_maximize(box(6, -5.0, 5.0), rastrigin(6), config, {}, &state), std::invalid_argument);
}

TEST(PsoTest, RescoreJudgesTheKeptBestsOnTheNewObjective) {
  PsoConfig config;
  config.particles = 10;
  config.max_iterations = 40;
  PsoSwarmState state;
  const PsoResult first = pso_maximize(box(3, -5.0, 5.0), sphere(3, 2.0), config, {}, &state);
  EXPECT_GT(first.best_fitness, -0.5);
  // The optimum moves: without a rescore the stale best (near 0 on the old objective)
  // would be kept; with it, the best is a value of the new objective.
  state.rescore();
  config.max_iterations = 1;
  const PsoResult second = pso_maximize(box(3, -5.0, 5.0), sphere(3, -2.0), config, {}, &state);
  EXPECT_EQ(second.evaluations, 20u);  // the rescore plus one iteration
  double best_new = -1e300;
  for (const double xd : second.best_position) EXPECT_LE(xd, 5.0);
  std::vector<double> f(1);
  sphere(3, -2.0)(second.best_position, f);
  best_new = f[0];
  EXPECT_EQ(second.best_fitness, best_new);
  EXPECT_LT(second.best_fitness, -5.0);  // all bests sit near +2, far from the new optimum at -2
}

TEST(PsoTest, EveryEvaluatedPositionIsInsideTheBox) {
  // The optimum lies outside the box, so the swarm presses against the walls.
  const std::vector<double> lo{-1.0, 0.0, 2.0};
  const std::vector<double> hi{1.0, 0.5, 3.0};
  PsoConfig config;
  config.particles = 20;
  config.max_iterations = 100;
  config.velocity_fraction = 2.0;  // allow overshooting moves
  std::size_t outside = 0;
  const auto inner = sphere(3, 10.0);
  const auto checked = [&](std::span<const double> x, std::span<double> f) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      for (std::size_t d = 0; d < 3; ++d) {
        if (x[i * 3 + d] < lo[d] || x[i * 3 + d] > hi[d]) ++outside;
      }
    }
    inner(x, f);
  };
  const PsoResult r = pso_maximize(PsoBounds{lo, hi}, checked, config);
  EXPECT_EQ(outside, 0u);
  // The best point is the corner nearest to (10, 10, 10).
  EXPECT_DOUBLE_EQ(r.best_position[0], 1.0);
  EXPECT_DOUBLE_EQ(r.best_position[1], 0.5);
  EXPECT_DOUBLE_EQ(r.best_position[2], 3.0);
}

TEST(PsoTest, EvaluationBudgetIsNeverExceeded) {
  PsoConfig config;
  config.particles = 7;
  config.max_iterations = 0;
  config.max_evaluations = 100;  // 14 swarms = 98 evaluations; a 15th would exceed it
  const PsoResult r = pso_maximize(box(2, -1.0, 1.0), sphere(2, 0.0), config);
  EXPECT_EQ(r.evaluations, 98u);
  EXPECT_EQ(r.iterations, 14u);
  EXPECT_EQ(r.stop, PsoStop::kEvaluations);
}

TEST(PsoTest, WallTimeLimitStops) {
  PsoConfig config;
  config.particles = 5;
  config.max_iterations = 0;
  config.max_seconds = 0.05;
  const PsoResult r = pso_maximize(box(2, -1.0, 1.0), sphere(2, 0.0), config);
  EXPECT_EQ(r.stop, PsoStop::kSeconds);
  EXPECT_GE(r.seconds, 0.05);
}

TEST(PsoTest, InitialPositionsSeedTheSwarmAndAreClamped) {
  PsoConfig config;
  config.particles = 4;
  config.max_iterations = 1;  // only the initial swarm is evaluated
  const std::vector<double> initial{0.25, -0.5, 9.0, -9.0};  // second one is outside
  std::vector<double> seen;
  const auto record = [&](std::span<const double> x, std::span<double> f) {
    seen.assign(x.begin(), x.end());
    for (auto& v : f) v = 0.0;
  };
  pso_maximize(box(2, -1.0, 1.0), record, config, initial);
  ASSERT_EQ(seen.size(), 8u);
  EXPECT_EQ(seen[0], 0.25);
  EXPECT_EQ(seen[1], -0.5);
  EXPECT_EQ(seen[2], 1.0);
  EXPECT_EQ(seen[3], -1.0);
}

TEST(PsoTest, NonFiniteFitnessNeverBecomesBest) {
  PsoConfig config;
  config.particles = 10;
  config.max_iterations = 30;
  // NaN on the positive half of x0, which also holds the sphere's optimum.
  const auto f = [](std::span<const double> x, std::span<double> out) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = x[i * 2] > 0.0 ? std::nan("") : -(x[i * 2] - 0.5) * (x[i * 2] - 0.5) - x[i * 2 + 1] * x[i * 2 + 1];
    }
  };
  const PsoResult r = pso_maximize(box(2, -1.0, 1.0), f, config);
  EXPECT_TRUE(std::isfinite(r.best_fitness));
  EXPECT_LE(r.best_position[0], 0.0);
}

TEST(PsoTest, RejectsBadConfiguration) {
  PsoConfig config;
  const auto f = sphere(2, 0.0);
  EXPECT_THROW(pso_maximize(PsoBounds{}, f, config), std::invalid_argument);
  EXPECT_THROW(pso_maximize(PsoBounds{{0.0, 1.0}, {1.0, 1.0}}, f, config), std::invalid_argument);
  EXPECT_THROW(pso_maximize(PsoBounds{{0.0}, {1.0, 2.0}}, f, config), std::invalid_argument);
  PsoConfig none = config;
  none.max_iterations = 0;
  EXPECT_THROW(pso_maximize(box(2, 0, 1), f, none), std::invalid_argument);
  PsoConfig tiny = config;
  tiny.max_evaluations = 5;  // less than one swarm of 100
  EXPECT_THROW(pso_maximize(box(2, 0, 1), f, tiny), std::invalid_argument);
  const std::vector<double> odd{0.1, 0.2, 0.3};
  EXPECT_THROW(pso_maximize(box(2, 0, 1), f, config, odd), std::invalid_argument);
  EXPECT_THROW(parse_topology("wheel"), std::invalid_argument);
}

TEST(PsoTest, WritesCurveCsv) {
  PsoConfig config;
  config.particles = 5;
  config.max_iterations = 3;
  const PsoResult r = pso_maximize(box(1, -1.0, 1.0), sphere(1, 0.0), config);
  const std::string path = std::string(FUZZYRL_BINARY_DIR) + "/pso_curve_test.csv";
  write_curve_csv(path, r.curve);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "iteration,evaluations,seconds,best,mean");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
  EXPECT_THROW(write_curve_csv("/nonexistent-dir/x.csv", r.curve), std::runtime_error);
}

}  // namespace
}  // namespace fuzzyrl::trainer
