// `fuzzyrl dataset` as a real process: same seed same bytes, progress on stderr,
// --json prints one object, IB setpoints, and bad options refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace fuzzyrl::plants {
namespace {

using test_support::run_command;
using test_support::read_file;

// A per-process scratch folder (ctest runs test processes in parallel).
std::string scratch_path(const std::string& name) {
  return (test_support::process_temp_dir("plants_cli") / name).string();
}

const std::string kCli = FUZZYRL_CLI;

TEST(PlantsDatasetCli, SameSeedSameBytesAndProgressOnStderr) {
  const std::string a = scratch_path("a.csv"), b = scratch_path("b.csv");
  const std::string args = " --plant cartpole --seed 5 --trajectories 6 --steps 20";
  const auto ra = run_command(kCli + " dataset" + args + " --out " + a);
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  const auto rb = run_command(kCli + " dataset" + args + " --threads 1 --out " + b);
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(read_file(a), read_file(b));
  EXPECT_NE(ra.err.find("dataset cartpole: 100%"), std::string::npos) << ra.err;
  EXPECT_NE(ra.out.find("120 rows"), std::string::npos) << ra.out;
  const Dataset data = read_dataset(a);
  EXPECT_EQ(data.rows, 120u);
  EXPECT_FALSE(std::filesystem::exists(a + ".part"));
}

TEST(PlantsDatasetCli, JsonPrintsExactlyOneObject) {
  const std::string path = scratch_path("j.csv");
  const auto r = run_command(kCli + " dataset --plant cartpole --trajectories 3 --steps 4 --json --out " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is on stdout
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("rows"), 12);
  EXPECT_EQ(j.at("plant"), "cartpole");
  EXPECT_EQ(j.at("seed"), 1);
  EXPECT_EQ(j.at("out"), path);
}

TEST(PlantsDatasetCli, IbSetpointsCycleEveryPerSetpointTrajectories) {
  const std::string path = scratch_path("ib.csv");
  const auto r =
      run_command(kCli + " dataset --plant ib --trajectories 4 --steps 5 --per-setpoint 2 --out " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Dataset data = read_dataset(path);
  ASSERT_EQ(data.plant, "ib");
  ASSERT_EQ(data.rows, 20u);
  const double expected[4] = {10, 10, 20, 20};
  for (std::size_t row = 0; row < data.rows; ++row) {
    EXPECT_EQ(data.at(row, data.column("p")), expected[row / 5]) << "row " << row;
  }
}

TEST(PlantsDatasetCli, BadOptionsAreRefused) {
  const std::string path = scratch_path("bad.csv");
  EXPECT_NE(run_command(kCli + " dataset --plant pendulum --out " + path).exit_code, 0);
  EXPECT_NE(run_command(kCli + " dataset --plant cartpole --steps 0 --out " + path).exit_code, 0);
  EXPECT_NE(run_command(kCli + " dataset --plant cartpole").exit_code, 0);  // --out is required
  auto r = run_command(kCli + " dataset --plant cartpole --per-setpoint 3 --out " + path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--per-setpoint"), std::string::npos) << r.err;
  r = run_command(kCli + " dataset --plant cartpole --out /nonexistent/dir/x.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/dir/x.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace fuzzyrl::plants
