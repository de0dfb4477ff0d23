// Golden replay: every golden file reproduced through the recorded draws, and from
// the seed with the numpy-compatible generator (README "Replaying the recorded draws").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "plants/ib/ib_golden.hpp"
#include "ib_test_util.hpp"

namespace fuzzyrl::plants {
namespace {

using test::golden_cases;
using test::golden_path;
using test::GoldenCase;

class PlantsIbGolden : public ::testing::TestWithParam<GoldenCase> {};

std::string case_name(const ::testing::TestParamInfo<GoldenCase>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  return name;
}

TEST_P(PlantsIbGolden, ReplayReproducesEveryColumn) {
  const auto& c = GetParam();
  const auto file = read_ib_golden(golden_path(c.file));
  ASSERT_EQ(file.rows.size(), 1001u);
  const auto report = replay_ib_golden(file, c.setpoint, c.stationary);
  EXPECT_EQ(report.rows, 1001u);
  // Integer columns must match exactly: any mismatch there is >= 1 > 1e-9.
  EXPECT_LE(report.max_abs_err, 1e-9) << "worst column " << report.worst_column << " at step " << report.worst_step;
  EXPECT_EQ(report.draws_left, 0u);
}

TEST_P(PlantsIbGolden, NumpyGeneratorFromSeedReproducesRows) {
  const auto& c = GetParam();
  const auto file = read_ib_golden(golden_path(c.file));
  const auto report = replay_ib_golden_seeded(file, c.setpoint, c.stationary, c.env_seed);
  EXPECT_EQ(report.rows, 1001u);
  EXPECT_LE(report.max_abs_err, 1e-9) << "worst column " << report.worst_column << " at step " << report.worst_step;
}

TEST_P(PlantsIbGolden, ManifestAgrees) {
  const auto& c = GetParam();
  const auto entry = find_ib_manifest_entry(golden_path("manifest.csv"), c.file);
  ASSERT_TRUE(entry.has_value());
  EXPECT_EQ(entry->setpoint_initial, c.setpoint);
  EXPECT_EQ(entry->stationary, c.stationary);
  EXPECT_EQ(entry->env_seed, c.env_seed);
}

INSTANTIATE_TEST_SUITE_P(Files, PlantsIbGolden, ::testing::ValuesIn(golden_cases()), case_name);

// The full state of any golden row is enough to restart the benchmark: from row t,
// replaying the draws of rows t+1.. reproduces the rest of the file.
TEST(PlantsIbGoldenRestart, FullStateOfARowRestartsExactly) {
  const auto file = read_ib_golden(golden_path("ib_p050_edge.csv"));
  const auto draws = ib_golden_draws(file);
  for (std::size_t start : {1u, 137u, 500u, 999u}) {
    std::vector<double> vec = file.rows[start].state;
    vec.push_back(0.0);  // init: the history is filled after the constructor
    IbState state = ib_state_from_vector(vec);
    std::vector<IbDraw> rest;
    for (const auto& d : draws) {
      if (d.step > static_cast<long>(start)) rest.push_back(d);
    }
    IbReplayRandom rng(rest);
    const IbModel model(true);
    double max_err = 0.0;
    for (std::size_t t = start + 1; t < file.rows.size(); ++t) {
      const auto& a = file.rows[t].action;
      model.step(state, a[0], a[1], a[2], rng);
      double out[kIbStateSize];
      ib_state_to_vector(state, out);
      for (std::size_t k = 0; k < file.rows[t].state.size(); ++k) {
        max_err = std::max(max_err, std::abs(out[k] - file.rows[t].state[k]));
      }
    }
    EXPECT_LE(max_err, 1e-9) << "restart from row " << start;
    EXPECT_EQ(rng.draws_left(), 0u);
  }
}

// The replay source catches ordering bugs: a queue with one draw swapped fails at
// the step where it happens and names both kinds.
TEST(PlantsIbGoldenReplay, KindMismatchFailsNamingStepAndKinds) {
  const auto file = read_ib_golden(golden_path("ib_p010_zero.csv"));
  auto draws = ib_golden_draws(file);
  // Row 0 has RandInt, U, U, then Exp, Exp, U, U, ...: swap an Exp with a U of step 3.
  std::size_t first = 0;
  while (draws[first].step != 3) ++first;
  ASSERT_EQ(draws[first].kind, IbDrawKind::kExponential);
  std::swap(draws[first + 1], draws[first + 2]);
  IbReplayRandom rng(draws);
  const IbModel model(true);
  IbState state;
  model.reset(state, 10, rng);
  model.step(state, 0, 0, 0, rng);
  model.step(state, 0, 0, 0, rng);
  try {
    model.step(state, 0, 0, 0, rng);
    FAIL() << "expected a draw-kind mismatch";
  } catch (const IbReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("step 3"), std::string::npos) << what;
    EXPECT_NE(what.find("asked for Exp"), std::string::npos) << what;
    EXPECT_NE(what.find("has U"), std::string::npos) << what;
  }
}

TEST(PlantsIbGoldenReplay, MissingAndExtraDrawsAreReported) {
  const auto file = read_ib_golden(golden_path("ib_p010_zero.csv"));
  auto draws = ib_golden_draws(file);
  draws.push_back({IbDrawKind::kStdNormal, 0.5, 1001});
  const auto report = [&] {
    IbReplayRandom rng(draws);
    const IbModel model(true);
    IbState state;
    model.reset(state, 10, rng);
    for (std::size_t t = 1; t < file.rows.size(); ++t) model.step(state, 0, 0, 0, rng);
    return rng.draws_left();
  }();
  EXPECT_EQ(report, 1u);

  draws.resize(draws.size() - 2);  // now the last Z of step 1000 is missing
  IbReplayRandom rng(draws);
  const IbModel model(true);
  IbState state;
  model.reset(state, 10, rng);
  for (std::size_t t = 1; t < 1000; ++t) model.step(state, 0, 0, 0, rng);
  EXPECT_THROW(model.step(state, 0, 0, 0, rng), IbReplayError);
}

TEST(PlantsIbGoldenReplay, BernoulliValueMustBeZeroOrOne) {
  IbReplayRandom rng({{IbDrawKind::kBernoulli, 0.5, 7}});
  EXPECT_THROW(rng.bernoulli(0.3), IbReplayError);
}

// The in-memory readers (what tests/fuzz drives) read what the file readers read, and
// skip a UTF-8 byte-order mark: a manifest starting with one reported "required column
// 'file' is missing".
TEST(PlantsIbGoldenStreams, StreamReadersMatchTheFileReadersAndSkipAByteOrderMark) {
  std::ifstream golden(golden_path("ib_p050_edge.csv"));
  std::string header, row0, row1;
  std::getline(golden, header);
  std::getline(golden, row0);
  std::getline(golden, row1);
  std::istringstream with_bom("\xEF\xBB\xBF" + header + "\n" + row0 + "\n" + row1 + "\n");
  const IbGoldenFile file = read_ib_golden(with_bom, "g.csv");
  ASSERT_EQ(file.rows.size(), 2u);
  EXPECT_EQ(file.path, "g.csv");
  const IbGoldenFile from_file = read_ib_golden(golden_path("ib_p050_edge.csv"));
  EXPECT_EQ(file.rows[1].state, from_file.rows[1].state);
  std::istringstream empty("");
  EXPECT_THROW(read_ib_golden(empty, "g.csv"), IbFormatError);

  std::ifstream manifest(golden_path("manifest.csv"));
  std::stringstream text;
  text << manifest.rdbuf();
  std::istringstream manifest_with_bom("\xEF\xBB\xBF" + text.str());
  const auto entry = find_ib_manifest_entry(manifest_with_bom, "m.csv", "ib_p050_edge.csv");
  ASSERT_TRUE(entry.has_value());
  EXPECT_EQ(entry->setpoint_initial, 50.0);
  EXPECT_EQ(entry->env_seed, 3050u);
  std::istringstream again(text.str());
  EXPECT_FALSE(find_ib_manifest_entry(again, "m.csv", "ib_p051_none.csv").has_value());
}

}  // namespace
}  // namespace fuzzyrl::plants
