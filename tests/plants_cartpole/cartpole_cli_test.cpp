// `fuzzyrl plant trace`: the states it prints are the plant's, and bad input (a
// malformed line, a NaN action, a bad --init) is refused naming the line/entry with
// a non-zero exit code.
#include <gtest/gtest.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "tests/plants_cartpole/run_command.hpp"

namespace fuzzyrl::plants {
namespace {

using testing::run_command;
using testing::scratch_path;

const std::string kCli = FUZZYRL_CLI;

std::string write_actions(const std::string& name, const std::string& text) {
  const std::string path = scratch_path(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::vector<std::vector<double>> parse_rows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) {
      double v = 0;
      std::from_chars(field.data(), field.data() + field.size(), v);
      row.push_back(v);
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(PlantsCartpoleCli, TracePrintsThePlantStateAfterEveryStep) {
  const std::vector<double> forces{10, -45, 0, 3.5, 30, -30, 12.25};
  std::string text = "force\n";  // optional header
  for (double f : forces) text += std::to_string(f) + "\n";
  text += "\n";  // blank trailing line
  const std::string actions = write_actions("trace.csv", text);
  const auto r = run_command(kCli + " plant trace --plant cartpole --init 3.0,0.1,-0.5,0.2 --actions " + actions);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "theta,theta_dot,rho,rho_dot");
  const auto rows = parse_rows(r.out);
  ASSERT_EQ(rows.size(), forces.size());

  CartPolePlant plant;
  auto state = plant.make_state();
  const double init[4] = {3.0, 0.1, -0.5, 0.2};
  plant.set_full_state(*state, init, 0);
  for (std::size_t i = 0; i < forces.size(); ++i) {
    double obs[4];
    const double f = std::stod(std::to_string(forces[i]));
    plant.step(*state, std::span<const double>(&f, 1), obs);
    ASSERT_EQ(rows[i], (std::vector<double>{obs[0], obs[1], obs[2], obs[3]})) << "line " << i + 2;
  }
}

struct BadTrace {
  const char* label;
  std::string actions;  // file contents
  std::string init;
  std::string expected;  // in stderr
};

void PrintTo(const BadTrace& bad, std::ostream* os) { *os << bad.label; }

class PlantsCartpoleCliBadInput : public ::testing::TestWithParam<BadTrace> {};

TEST_P(PlantsCartpoleCliBadInput, IsRefusedWithAMessageAndNonZeroExit) {
  const BadTrace& bad = GetParam();
  const std::string path = write_actions(std::string(bad.label) + ".csv", bad.actions);
  const auto r = run_command(kCli + " plant trace --plant cartpole --init " + bad.init + " --actions " + path);
  EXPECT_NE(r.exit_code, 0);
  std::string expected = bad.expected;
  const auto at = expected.find("FILE");
  if (at != std::string::npos) expected.replace(at, 4, path);
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "printed states for refused input: " << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Table, PlantsCartpoleCliBadInput,
    ::testing::Values(BadTrace{"nan_action", "1\n2\nnan\n", "0,0,0,0", "FILE:3: action is NaN or infinite"},
                      BadTrace{"inf_action", "inf\n", "0,0,0,0", "FILE:1: action is NaN or infinite"},
                      BadTrace{"two_values", "1\n2,3\n", "0,0,0,0", "FILE:2: expected 1 value(s) (force), got 2"},
                      BadTrace{"not_a_number", "1\n\n1.5e\n", "0,0,0,0", "FILE:3: force: '1.5e' is not a number"},
                      BadTrace{"empty_value", "1\n ,\n", "0,0,0,0", "FILE:2: expected 1 value(s)"},
                      BadTrace{"init_nan", "1\n", "0,nan,0,0", "--init: cartpole: full state entry theta_dot"},
                      BadTrace{"init_short", "1\n", "0,0,0", "--init: expected 4 values"},
                      BadTrace{"init_text", "1\n", "0,0,x,0", "--init: rho: 'x' is not a number"}),
    [](const ::testing::TestParamInfo<BadTrace>& param_info) { return std::string(param_info.param.label); });

TEST(PlantsCartpoleCli, MissingActionsFileAndUnknownPlantAreRefused) {
  auto r = run_command(kCli + " plant trace --plant cartpole --actions /nonexistent/actions.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/actions.csv"), std::string::npos) << r.err;
  const std::string actions = write_actions("ok.csv", "1\n");
  r = run_command(kCli + " plant trace --plant pendulum --actions " + actions);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("pendulum"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace fuzzyrl::plants
