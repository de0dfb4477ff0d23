// `fuzzyrl ib-replay` as a real process: a golden file (setpoint and mode from the
// manifest), corrupted copies written to a temporary folder, and wrong options.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = fuzzyrl::test_support;

using test_support::CommandResult;

class PlantsIbCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    temp_ = std::make_unique<test_support::TempDir>(std::string("ib_cli_") + info->name());
    dir_ = temp_->path();
  }
  void TearDown() override { temp_.reset(); }

  CommandResult run(const std::string& args) const {
    return test_support::run_command(std::string(FUZZYRL_CLI) + " ib-replay " + args);
  }

  // A copy of a golden file with line `line_no` (1 = header) passed through `edit`.
  template <class Edit>
  fs::path corrupted_copy(const std::string& name, std::size_t line_no, Edit edit) const {
    std::ifstream in(std::string(FUZZYRL_IB_GOLDEN_DIR) + "/" + name);
    const fs::path out_path = dir_ / name;
    std::ofstream out(out_path);
    std::string line;
    std::size_t k = 0;
    while (std::getline(in, line)) {
      ++k;
      if (k == line_no) line = edit(line);
      out << line << '\n';
    }
    return out_path;
  }

  std::unique_ptr<test_support::TempDir> temp_;
  fs::path dir_;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  return f;
}

std::string join(const std::vector<std::string>& f) {
  std::string s;
  for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
  return s;
}

// Column indices of the golden header.
constexpr std::size_t kColV = 17;
constexpr std::size_t kColNormal = 14;  // fat_normal_alpha

TEST_F(PlantsIbCli, GoldenFileReplaysExactlyWithManifest) {
  for (const char* name : {"ib_p010_edge.csv", "ib_p100_nonstationary_random.csv"}) {
    const auto r = run(std::string(FUZZYRL_IB_GOLDEN_DIR) + "/" + name + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);  // exactly one JSON object
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j.size(), 4u);
    EXPECT_EQ(j.at("rows").get<int>(), 1001);
    EXPECT_LE(j.at("max_abs_err").get<double>(), 1e-9);
    EXPECT_TRUE(j.at("worst_column").is_string());
    EXPECT_EQ(j.at("draws_left").get<int>(), 0);
  }
}

TEST_F(PlantsIbCli, MalformedFileNamesLineAndColumn) {
  const auto path = corrupted_copy("ib_p050_random.csv", 50, [](const std::string& line) {
    auto f = split(line);
    f[kColV] = "12.x";
    return join(f);
  });
  const auto r = run(path.string() + " --setpoint 50 --json");
  EXPECT_EQ(r.exit_code, 2);
  // With --json the error is also the one JSON object on stdout.
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["exit_code"], 2);
  EXPECT_NE(j["error"].get<std::string>().find("line 50"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("line 50"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'v'"), std::string::npos) << r.err;
}

TEST_F(PlantsIbCli, ShortRowIsMalformed) {
  const auto path = corrupted_copy("ib_p050_zero.csv", 7, [](const std::string& line) {
    return line.substr(0, line.rfind(','));
  });
  const auto r = run(path.string() + " --setpoint 50 --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("line 7"), std::string::npos) << r.err;
}

TEST_F(PlantsIbCli, DrawKindMismatchFailsNamingStepAndKinds) {
  // An N draw recorded where the reference made none (line 12 = step 10).
  const auto path = corrupted_copy("ib_p050_zero.csv", 12, [](const std::string& line) {
    auto f = split(line);
    f[kColNormal] = "2.5";
    return join(f);
  });
  const auto r = run(path.string() + " --setpoint 50 --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("step 10"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("asked for Z"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has N"), std::string::npos) << r.err;
}

TEST_F(PlantsIbCli, WrongSetpointIsAFailedCheck) {
  const auto r = run(std::string(FUZZYRL_IB_GOLDEN_DIR) + "/ib_p050_zero.csv --setpoint 40 --json");
  EXPECT_EQ(r.exit_code, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j.at("max_abs_err").get<double>(), 1e-9);
  EXPECT_FALSE(j.at("worst_column").get<std::string>().empty());
}

TEST_F(PlantsIbCli, NoSetpointAndNoManifestIsAUserError) {
  const auto path = corrupted_copy("ib_p050_zero.csv", 0, [](const std::string& line) { return line; });
  const auto r = run(path.string() + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--setpoint"), std::string::npos) << r.err;
}

}  // namespace
