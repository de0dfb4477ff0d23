// Statistics over many seeds against golden/stats.csv (README "stats.csv"):
//  - the port's own generator (IbFastRandom), 400 seeds, with the README's
//    acceptance rule for means and standard deviations;
//  - the numpy-compatible generator with the reference's seeds 100000..100199,
//    which must give the reference's figures to the digits stats.csv prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "plants/ib/ib.hpp"
#include "plants/ib/ib_golden.hpp"
#include "ib_test_util.hpp"

namespace fuzzyrl::plants {
namespace {

struct RefEntry {
  double setpoint;
  std::string sequence;  // random | zero
  std::string step;      // 1, 10, 100, 500, 1000, avg1-1000
  std::string quantity;  // c | f | reward
  double mean, sd, sem;
};

std::vector<RefEntry> read_stats() {
  std::ifstream in(test::golden_path("stats.csv"));
  std::string line;
  std::getline(in, line);  // header
  std::vector<RefEntry> entries;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> f;
    std::string field;
    while (std::getline(row, field, ',')) f.push_back(field);
    if (f.size() != 8) continue;
    entries.push_back({std::stod(f[0]), f[1], f[2], f[3], std::stod(f[5]), std::stod(f[6]), std::stod(f[7])});
  }
  return entries;
}

// Per-seed values of each (step, quantity) for one setpoint and action sequence.
using Samples = std::map<std::string, std::vector<double>>;  // key "step/quantity"

template <class Rng>
Samples run_protocol(double setpoint, const std::vector<std::array<double, 3>>& actions, std::uint64_t first_seed,
                     int n_seeds) {
  const IbModel model(true);
  const int marks[] = {1, 10, 100, 500, 1000};
  Samples out;
  for (int s = 0; s < n_seeds; ++s) {
    Rng rng(static_cast<std::uint32_t>(first_seed + static_cast<std::uint64_t>(s)));
    IbState state;
    model.reset(state, setpoint, rng);
    double sum_c = 0, sum_f = 0, sum_r = 0;
    std::size_t next_mark = 0;
    for (int t = 1; t <= 1000; ++t) {
      const auto& a = actions[static_cast<std::size_t>(t - 1)];
      model.step(state, a[0], a[1], a[2], rng);
      sum_c += state.c;
      sum_f += state.f;
      sum_r += state.reward;
      if (next_mark < 5 && t == marks[next_mark]) {
        const std::string step = std::to_string(t);
        out[step + "/c"].push_back(state.c);
        out[step + "/f"].push_back(state.f);
        out[step + "/reward"].push_back(state.reward);
        ++next_mark;
      }
    }
    out["avg1-1000/c"].push_back(sum_c / 1000);
    out["avg1-1000/f"].push_back(sum_f / 1000);
    out["avg1-1000/reward"].push_back(sum_r / 1000);
  }
  return out;
}

void mean_sd(const std::vector<double>& x, double& mean, double& sd) {
  double sum = 0;
  for (double v : x) sum += v;
  mean = sum / static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  sd = std::sqrt(ss / static_cast<double>(x.size() - 1));  // ddof = 1, as stats.csv
}

std::vector<std::array<double, 3>> action_sequence(double setpoint, const std::string& kind) {
  std::vector<std::array<double, 3>> actions(1000, {0.0, 0.0, 0.0});
  if (kind == "zero") return actions;
  char name[64];
  std::snprintf(name, sizeof name, "ib_p%03d_random.csv", static_cast<int>(setpoint));
  const auto file = read_ib_golden(test::golden_path(name));
  for (std::size_t t = 1; t <= 1000; ++t) {
    actions[t - 1] = {file.rows[t].action[0], file.rows[t].action[1], file.rows[t].action[2]};
  }
  return actions;
}

template <class Rng>
std::map<std::string, Samples> run_all(std::uint64_t first_seed, int n_seeds) {
  std::map<std::string, Samples> all;
  for (double p : {10.0, 50.0, 100.0}) {
    for (const char* kind : {"random", "zero"}) {
      all[std::to_string(static_cast<int>(p)) + kind] =
          run_protocol<Rng>(p, action_sequence(p, kind), first_seed, n_seeds);
    }
  }
  return all;
}

TEST(PlantsIbStats, OwnGeneratorMatchesReferenceStatistics) {
  constexpr int kSeeds = 400;
  const auto refs = read_stats();
  ASSERT_EQ(refs.size(), 108u);
  const auto all = run_all<IbFastRandom>(1, kSeeds);
  double worst_mean_ratio = 0;  // |diff| / allowed, reported for docs/notes/ib.md
  double worst_sd_ratio = 0;
  for (const auto& ref : refs) {
    const auto& x = all.at(std::to_string(static_cast<int>(ref.setpoint)) + ref.sequence).at(ref.step + "/" + ref.quantity);
    double m = 0, sd = 0;
    mean_sd(x, m, sd);
    const std::string what = "p=" + std::to_string(ref.setpoint) + " " + ref.sequence + " step " + ref.step + " " +
                             ref.quantity + ": port mean " + std::to_string(m) + " sd " + std::to_string(sd) +
                             ", reference mean " + std::to_string(ref.mean) + " sd " + std::to_string(ref.sd);
    // README: |m_port - m_ref| <= 4 sqrt(sem_ref^2 + sd_port^2 / N).
    const double mean_tolerance = 4 * std::sqrt(ref.sem * ref.sem + sd * sd / kSeeds);
    EXPECT_LE(std::abs(m - ref.mean), mean_tolerance) << what;
    // README: std within 25%, or within 0.5 absolute where the reference std is ~0.
    const double sd_tolerance = ref.sd < 1e-6 ? 0.5 : 0.25 * ref.sd;
    EXPECT_LE(std::abs(sd - ref.sd), sd_tolerance) << what;
    if (mean_tolerance > 0) worst_mean_ratio = std::max(worst_mean_ratio, std::abs(m - ref.mean) / mean_tolerance);
    worst_sd_ratio = std::max(worst_sd_ratio, std::abs(sd - ref.sd) / sd_tolerance);
  }
  std::printf("own generator, %d seeds, 108 entries: worst |mean diff| = %.2f of the allowed, worst |sd diff| = %.2f of the allowed\n",
              kSeeds, worst_mean_ratio, worst_sd_ratio);
}

// The reference protocol itself: the numpy generator with seeds 100000..100199
// reproduces the printed figures (10 significant digits).
TEST(PlantsIbStats, NumpyGeneratorReproducesReferenceFigures) {
  const auto refs = read_stats();
  const auto all = run_all<IbNumpyRandom>(100000, 200);
  for (const auto& ref : refs) {
    const auto& x = all.at(std::to_string(static_cast<int>(ref.setpoint)) + ref.sequence).at(ref.step + "/" + ref.quantity);
    double m = 0, sd = 0;
    mean_sd(x, m, sd);
    const std::string what = "p=" + std::to_string(ref.setpoint) + " " + ref.sequence + " step " + ref.step + " " +
                             ref.quantity;
    EXPECT_NEAR(m, ref.mean, 1e-8 * std::max(1.0, std::abs(ref.mean))) << what;
    EXPECT_NEAR(sd, ref.sd, 1e-8 * std::max(1.0, ref.sd)) << what;
  }
}

}  // namespace
}  // namespace fuzzyrl::plants
