// `fuzzyrl plant trace`: the states it prints are the plant's, and bad input (a
// malformed line, a NaN action, a bad --init) is refused naming the line/entry with
// a non-zero exit code. With --policy: the time, state and action columns, the
// actions reproduce the states through --actions, and bad option combinations exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace fuzzyrl::plants {
namespace {

using test_support::run_command;

// A per-process scratch folder (ctest runs test processes in parallel).
std::string scratch_path(const std::string& name) {
  return (test_support::process_temp_dir("plants_cli") / name).string();
}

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

// A cart-pole policy file: one rule base on the force with the given rules (JSON).
std::string write_policy(const std::string& name, const std::string& rules) {
  return write_actions(name, R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "cartpole", "version": 1,
                                 "rule_bases": [{"action": "force", "alpha": 1.5, "rules": )" +
                                 rules + "}]}");
}

// A valid IB policy (zero deltas), for a cart-pole trace to refuse.
std::string write_ib_policy(const std::string& name) {
  std::string bases;
  for (const char* action : {"delta_v", "delta_g", "delta_h"}) {
    bases += std::string(bases.empty() ? "" : ", ") + R"({"action": ")" + action +
             R"(", "alpha": 1.0, "rules": [{"output": 0.0, "dims": []}]})";
  }
  return write_actions(name, R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "ib", "version": 1,
                                 "rule_bases": [)" + bases + "]}");
}

const char* kZeroRules = R"([{"output": 0.0, "dims": []}])";
// Pushes against theta_dot, and a little towards the cart's centre.
const char* kPushRules = R"([{"output": 0.8, "dims": [{"input": "theta_dot", "center": -3.0, "sigma": 2.0}]},
                             {"output": -0.8, "dims": [{"input": "theta_dot", "center": 3.0, "sigma": 2.0}]},
                             {"output": -0.3, "dims": [{"input": "rho", "center": 1.0, "sigma": 0.7}]}])";

std::vector<double> column(const std::vector<std::vector<double>>& rows, std::size_t c) {
  std::vector<double> out;
  for (const auto& r : rows) out.push_back(r.at(c));
  return out;
}

TEST(PlantsCartpoleCli, TracePolicyPrintsTimeStateAndActionEveryStep) {
  // The zero policy from the hanging state: no force, the pole stays down.
  const std::string policy = write_policy("zero.json", kZeroRules);
  const auto r = run_command(kCli + " plant trace --plant cartpole --init 3.14159,0,0,0 --policy " + policy +
                             " --steps 50");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "t,theta,theta_dot,rho,rho_dot,force");
  const auto rows = parse_rows(r.out);
  ASSERT_EQ(rows.size(), 50u);
  CartPolePlant plant;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 6u) << "row " << k;
    EXPECT_NEAR(rows[k][0], static_cast<double>(k + 1) * plant.control_period(), 1e-12) << "row " << k;
    EXPECT_GT(std::fabs(rows[k][1]), 3.0) << "row " << k << ": the unforced pole left the hanging state";
    EXPECT_NEAR(rows[k][3], 0.0, 1e-3) << "row " << k;
    EXPECT_EQ(rows[k][5], 0.0) << "row " << k;
  }
}

TEST(PlantsCartpoleCli, TracePolicyActionsReproduceItsStatesThroughActions) {
  const std::string policy = write_policy("push.json", kPushRules);
  const std::string init = "2.8,1.5,0.4,-0.3";
  const auto closed = run_command(kCli + " plant trace --plant cartpole --init " + init + " --policy " + policy +
                                  " --steps 120");
  ASSERT_EQ(closed.exit_code, 0) << closed.err;
  const auto rows = parse_rows(closed.out);
  ASSERT_EQ(rows.size(), 120u);
  // The policy acts: not one constant force.
  const auto forces = column(rows, 5);
  EXPECT_NE(*std::min_element(forces.begin(), forces.end()), *std::max_element(forces.begin(), forces.end()));
  // The printed actions, fed back open loop from the same state, give the same states bit for bit.
  const std::size_t header_end = closed.out.find('\n') + 1;
  std::string actions = "force\n";
  std::istringstream in(closed.out.substr(header_end));
  for (std::string line; std::getline(in, line);) actions += line.substr(line.rfind(',') + 1) + "\n";
  const auto open = run_command(kCli + " plant trace --plant cartpole --init " + init + " --actions " +
                                write_actions("push_actions.csv", actions));
  ASSERT_EQ(open.exit_code, 0) << open.err;
  const auto states = parse_rows(open.out);
  ASSERT_EQ(states.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(states[k], std::vector<double>(rows[k].begin() + 1, rows[k].begin() + 5)) << "step " << k + 1;
  }
}

struct BadPolicyTrace {
  const char* label;
  std::string options;   // after "plant trace --plant cartpole --init 3.14,0,0,0"; POLICY, ACTIONS replaced
  std::string expected;  // in stderr
};

void PrintTo(const BadPolicyTrace& bad, std::ostream* os) { *os << bad.label; }

class PlantsCartpoleCliBadPolicyOptions : public ::testing::TestWithParam<BadPolicyTrace> {};

TEST_P(PlantsCartpoleCliBadPolicyOptions, ExitTwoWithAClearMessageAndNoOutput) {
  const BadPolicyTrace& bad = GetParam();
  std::string options = bad.options;
  const auto replace = [&](const std::string& key, const std::string& value) {
    for (auto at = options.find(key); at != std::string::npos; at = options.find(key)) options.replace(at, key.size(), value);
  };
  replace("IBPOLICY", write_ib_policy("ib_policy.json"));
  replace("POLICY", write_policy("ok_policy.json", kZeroRules));
  replace("ACTIONS", write_actions("ok_actions.csv", "1\n"));
  const auto r = run_command(kCli + " plant trace --plant cartpole --init 3.14,0,0,0 " + options);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(bad.expected), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Table, PlantsCartpoleCliBadPolicyOptions,
    ::testing::Values(
        BadPolicyTrace{"both", "--policy POLICY --steps 5 --actions ACTIONS", "--actions and --policy exclude each other"},
        BadPolicyTrace{"neither", "", "give --actions FILE.csv or --policy POLICY.json"},
        BadPolicyTrace{"no_steps", "--policy POLICY", "--policy needs --steps N"},
        BadPolicyTrace{"zero_steps", "--policy POLICY --steps 0", "--policy needs --steps N"},
        BadPolicyTrace{"too_many_steps", "--policy POLICY --steps 1000001", "got 1000001"},
        BadPolicyTrace{"steps_with_actions", "--actions ACTIONS --steps 5", "--steps goes with --policy"},
        BadPolicyTrace{"missing_policy", "--policy /nonexistent/policy.json --steps 5", "--policy: /nonexistent/policy.json"},
        BadPolicyTrace{"other_plant", "--policy IBPOLICY --steps 5", "--policy: plant: policy is for plant 'ib'"}),
    [](const ::testing::TestParamInfo<BadPolicyTrace>& param_info) { return std::string(param_info.param.label); });

}  // namespace
}  // namespace fuzzyrl::plants
