// The paper's data sets: determinism (same seed, same bytes, whatever the thread
// count), the CSV layout, round trip through read_dataset and numpy, consistency with
// the plant, and table-driven rejection of bad files with line numbers.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "plants/dataset/dataset.hpp"

namespace fuzzyrl::plants {
namespace {

std::string generate(const DatasetConfig& config) {
  std::ostringstream out;
  generate_dataset(config, out);
  return out.str();
}

DatasetConfig small_cartpole(std::uint64_t seed = 1) {
  DatasetConfig config = paper_dataset_config("cartpole");
  config.trajectories = 7;
  config.steps = 25;
  config.seed = seed;
  return config;
}

// A file in a per-process temporary folder (ctest runs tests in parallel).
std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("fuzzyrl_dataset_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST(PlantsDataset, PaperProtocolDefaults) {
  const DatasetConfig cp = paper_dataset_config("cartpole");
  EXPECT_EQ(cp.plant, "cartpole");
  EXPECT_EQ(cp.trajectories, 100);
  EXPECT_EQ(cp.steps, 100);
  EXPECT_TRUE(cp.setpoints.empty());
  const DatasetConfig ib = paper_dataset_config("ib");
  EXPECT_EQ(ib.plant, "ib");
  EXPECT_EQ(ib.steps, 1000);
  EXPECT_EQ(ib.per_setpoint, 10);
  EXPECT_EQ(ib.setpoints, (std::vector<double>{10, 20, 30, 40, 50, 60, 70, 80, 90, 100}));
  EXPECT_EQ(ib.trajectories * ib.steps, 100000);
  EXPECT_THROW(paper_dataset_config("pendulum"), std::invalid_argument);
}

TEST(PlantsDataset, CartpoleHeaderNamesEveryColumn) {
  const std::string csv = generate(small_cartpole());
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "traj,step,theta,theta_dot,rho,rho_dot,force,next_theta,next_theta_dot,next_rho,next_rho_dot,reward");
}

TEST(PlantsDataset, SameSeedGivesSameBytesWhateverTheThreads) {
  DatasetConfig config = small_cartpole(42);
  config.threads = 1;
  const std::string one = generate(config);
  config.threads = 3;
  const std::string three = generate(config);
  config.threads = 0;
  const std::string all = generate(config);
  EXPECT_EQ(one, three);
  EXPECT_EQ(one, all);
  config.seed = 43;
  EXPECT_NE(one, generate(config));
}

TEST(PlantsDataset, RowsFollowTheProtocolAndThePlant) {
  const std::string path = temp_path("protocol.csv");
  DatasetConfig config = small_cartpole(5);
  {
    std::ofstream out(path);
    generate_dataset(config, out);
  }
  const Dataset data = read_dataset(path);
  ASSERT_EQ(data.plant, "cartpole");
  ASSERT_EQ(data.rows, static_cast<std::size_t>(config.trajectories * config.steps));
  const int traj = data.column("traj"), step = data.column("step"), force = data.column("force");
  const int reward = data.column("reward");
  const int obs[4] = {data.column("theta"), data.column("theta_dot"), data.column("rho"), data.column("rho_dot")};
  const int next[4] = {data.column("next_theta"), data.column("next_theta_dot"), data.column("next_rho"),
                       data.column("next_rho_dot")};
  EXPECT_EQ(data.column("no_such_column"), -1);

  CartPolePlant plant;
  auto state = plant.make_state();
  std::vector<double> distinct_starts;
  for (std::size_t r = 0; r < data.rows; ++r) {
    ASSERT_EQ(data.at(r, traj), static_cast<double>(r / 25));
    ASSERT_EQ(data.at(r, step), static_cast<double>(r % 25));
    ASSERT_GE(data.at(r, force), -30.0);
    ASSERT_LE(data.at(r, force), 30.0);
    if (data.at(r, step) == 0) {
      // theta ~ U[-pi, pi], the rest 0.
      EXPECT_LE(std::abs(data.at(r, obs[0])), std::numbers::pi);
      for (int k = 1; k < 4; ++k) EXPECT_EQ(data.at(r, obs[k]), 0.0);
      distinct_starts.push_back(data.at(r, obs[0]));
    } else {
      for (int k = 0; k < 4; ++k) ASSERT_EQ(data.at(r, obs[k]), data.at(r - 1, next[k])) << "row " << r;
    }
    // The real plant restarted from the row reproduces its transition bit for bit.
    const double row_state[4] = {data.at(r, obs[0]), data.at(r, obs[1]), data.at(r, obs[2]), data.at(r, obs[3])};
    plant.set_full_state(*state, row_state, 0);
    const double action = data.at(r, force);
    double reached[4];
    const StepResult result = plant.step(*state, std::span<const double>(&action, 1), reached);
    for (int k = 0; k < 4; ++k) ASSERT_EQ(reached[k], data.at(r, next[k])) << "row " << r;
    ASSERT_EQ(result.reward, data.at(r, reward));
  }
  std::sort(distinct_starts.begin(), distinct_starts.end());
  EXPECT_EQ(std::unique(distinct_starts.begin(), distinct_starts.end()), distinct_starts.end());
}

TEST(PlantsDataset, ReadBackGivesTheExactDoubles) {
  DatasetConfig config = small_cartpole(9);
  const std::string csv = generate(config);
  std::istringstream in(csv);
  const Dataset data = read_dataset(in, "memory");
  // Writing the values again with the same shortest round-trip format gives the
  // same text, so no digit was lost.
  std::ostringstream again;
  for (std::size_t c = 0; c < data.columns.size(); ++c) again << (c ? "," : "") << data.columns[c];
  again << '\n';
  for (std::size_t r = 0; r < data.rows; ++r) {
    for (std::size_t c = 0; c < data.columns.size(); ++c) {
      char buffer[32];
      const auto res = std::to_chars(buffer, buffer + sizeof buffer, data.at(r, static_cast<int>(c)));
      again << (c ? "," : "") << std::string(buffer, res.ptr);
    }
    again << '\n';
  }
  EXPECT_EQ(again.str(), csv);
}

TEST(PlantsDataset, NumpyLoadsTheFileAsItIs) {
  const std::string path = temp_path("numpy.csv");
  DatasetConfig config = small_cartpole(3);
  {
    std::ofstream out(path);
    generate_dataset(config, out);
  }
  const std::string script =
      "import numpy, sys\n"
      "d = numpy.genfromtxt(sys.argv[1], delimiter=',', names=True)\n"
      "assert d.shape == (175,), d.shape\n"
      "assert not numpy.isnan(d.view((float, len(d.dtype.names)))).any()\n"
      "assert list(d.dtype.names)[:3] == ['traj', 'step', 'theta'], d.dtype.names\n"
      "assert d['traj'][-1] == 6 and d['step'][-1] == 24\n"
      "assert (abs(d['force']) <= 30).all()\n";
  const std::string script_path = temp_path("load.py");
  write_file(script_path, script);
  const std::string command = "/usr/bin/python3 " + script_path + " " + path;
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

TEST(PlantsDataset, ProgressEndsAtOneAndNeverGoesBack) {
  DatasetConfig config = small_cartpole();
  config.trajectories = 30;
  config.threads = 2;
  std::vector<double> seen;
  std::ostringstream out;
  generate_dataset(config, out, [&](double f) { seen.push_back(f); });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
}

TEST(PlantsDataset, BadConfigIsRejectedNamingTheField) {
  auto expect_rejected = [](const DatasetConfig& config, const std::string& field) {
    std::ostringstream out;
    try {
      generate_dataset(config, out);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  DatasetConfig config = small_cartpole();
  config.trajectories = 0;
  expect_rejected(config, "trajectories");
  config = small_cartpole();
  config.steps = -1;
  expect_rejected(config, "steps");
  config = small_cartpole();
  config.setpoints = {50};
  expect_rejected(config, "setpoints");
  config = small_cartpole();
  config.plant = "pendulum";
  expect_rejected(config, "pendulum");
}

// ---------------------------------------------------------------------------
// IB data sets

DatasetConfig small_ib(std::uint64_t seed = 1) {
  DatasetConfig config = paper_dataset_config("ib");
  config.setpoints = {10, 70};
  config.per_setpoint = 2;
  config.trajectories = 5;  // setpoints 10, 10, 70, 70, 10
  config.steps = 30;
  config.seed = seed;
  return config;
}

TEST(PlantsDatasetIb, HeaderCarriesTheFullStateBeforeTheStep) {
  const std::string csv = generate(small_ib());
  std::istringstream in(csv);
  const Dataset data = read_dataset(in, "ib.csv");
  ASSERT_EQ(data.plant, "ib");
  const auto plant = make_plant("ib");
  std::vector<std::string> expected{"traj", "step", "v", "g", "h", "p", "c", "f", "delta_v", "delta_g", "delta_h",
                                    "next_v", "next_g", "next_h", "next_p", "next_c", "next_f", "reward"};
  for (const auto& n : plant->full_state_names()) expected.push_back("full_" + n);
  EXPECT_EQ(data.columns, expected);
  EXPECT_EQ(data.rows, 150u);
}

TEST(PlantsDatasetIb, SetpointsFollowTheTrajectoriesAndActionsStayInRange) {
  const std::string csv = generate(small_ib(4));
  std::istringstream in(csv);
  const Dataset data = read_dataset(in, "ib.csv");
  const double expected_setpoint[5] = {10, 10, 70, 70, 10};
  for (std::size_t r = 0; r < data.rows; ++r) {
    const auto t = static_cast<std::size_t>(data.at(r, data.column("traj")));
    ASSERT_EQ(data.at(r, data.column("p")), expected_setpoint[t]) << "row " << r;
    for (const char* a : {"delta_v", "delta_g", "delta_h"}) {
      ASSERT_GE(data.at(r, data.column(a)), -1.0);
      ASSERT_LE(data.at(r, data.column(a)), 1.0);
    }
    if (data.at(r, data.column("step")) > 0) {
      for (const char* o : {"v", "g", "h", "p", "c", "f"}) {
        ASSERT_EQ(data.at(r, data.column(o)), data.at(r - 1, data.column(std::string("next_") + o))) << "row " << r;
      }
    }
  }
}

TEST(PlantsDatasetIb, TheRealPlantRestartsExactlyFromAnyRow) {
  const std::string csv = generate(small_ib(8));
  std::istringstream in(csv);
  const Dataset data = read_dataset(in, "ib.csv");
  const auto plant = make_plant("ib");
  auto state = plant->make_state();
  const auto names = plant->full_state_names();
  std::vector<double> full(names.size()), observed(6), round_trip(names.size());
  for (std::size_t r = 0; r < data.rows; r += 7) {
    for (std::size_t k = 0; k < names.size(); ++k) full[k] = data.at(r, data.column("full_" + names[k]));
    plant->set_full_state(*state, full, 1);
    plant->observe(*state, observed);
    int k = 0;
    for (const char* o : {"v", "g", "h", "p", "c", "f"}) {
      ASSERT_EQ(observed[static_cast<std::size_t>(k++)], data.at(r, data.column(o))) << "row " << r << " " << o;
    }
    plant->get_full_state(*state, round_trip);
    ASSERT_EQ(round_trip, full) << "row " << r;
  }
}

TEST(PlantsDatasetIb, SameSeedSameBytesWhateverTheThreads) {
  DatasetConfig config = small_ib(11);
  config.threads = 1;
  const std::string one = generate(config);
  config.threads = 2;
  EXPECT_EQ(one, generate(config));
  config.seed = 12;
  EXPECT_NE(one, generate(config));
}

TEST(PlantsDatasetIb, MissingFullStateColumnIsRejected) {
  std::string csv = generate(small_ib());
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::string last = header.substr(header.rfind(',') + 1);
  ASSERT_EQ(last.rfind("full_", 0), 0u);
  csv.replace(csv.find("," + last), last.size() + 1, ",other");
  std::istringstream in(csv);
  try {
    read_dataset(in, "ib.csv");
    FAIL() << "accepted a file without " << last;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ib.csv:1: missing column '" + last + "'"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------
// Bad files: each is rejected with "PATH:LINE: reason".

const char* const kHeader =
    "traj,step,theta,theta_dot,rho,rho_dot,force,next_theta,next_theta_dot,next_rho,next_rho_dot,reward\n";
const char* const kRow = "0,0,0.5,0,0,0,1.5,0.49,-0.1,0.001,0.02,0\n";

struct BadFile {
  const char* label;
  std::string text;
  int line;
  const char* reason;  // a phrase the message must contain
};

// gtest names the parameter by its label (not a byte dump) in test listings.
void PrintTo(const BadFile& bad, std::ostream* os) { *os << bad.label; }

class PlantsDatasetBadFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(PlantsDatasetBadFile, IsRejectedWithLineAndReason) {
  const BadFile& bad = GetParam();
  const std::string path = temp_path(std::string(bad.label) + ".csv");
  write_file(path, bad.text);
  try {
    read_dataset(path);
    FAIL() << "accepted " << bad.label;
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path + ":" + std::to_string(bad.line) + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(bad.reason), std::string::npos) << message;
  }
}

std::string header_without(const std::string& column) {
  std::string h = kHeader;
  const auto at = h.find("," + column + ",");
  return h.erase(at, column.size() + 1);
}

INSTANTIATE_TEST_SUITE_P(
    Table, PlantsDatasetBadFile,
    ::testing::Values(
        BadFile{"empty_file", "", 1, "empty file"},
        BadFile{"header_only", kHeader, 1, "too few rows"},
        BadFile{"missing_column", header_without("next_rho") + "0,0,0.5,0,0,0,1.5,0.49,-0.1,0.02,0\n", 1,
                "missing column 'next_rho'"},
        BadFile{"duplicate_column", std::string("rho,") + kHeader + "1," + kRow, 1, "duplicate column 'rho'"},
        BadFile{"unknown_plant", "traj,step,x,y\n0,0,1,2\n", 1, "unknown plant"},
        BadFile{"nan", std::string(kHeader) + kRow + "0,1,nan,0,0,0,1.5,0.49,-0.1,0.001,0.02,0\n", 3,
                "column 'theta': 'nan' is not finite"},
        BadFile{"inf", std::string(kHeader) + kRow + kRow + "0,1,0,0,0,0,-inf,0.49,-0.1,0.001,0.02,0\n", 4,
                "column 'force': '-inf' is not finite"},
        BadFile{"non_numeric", std::string(kHeader) + "0,0,0.5,0,abc,0,1.5,0.49,-0.1,0.001,0.02,0\n", 2,
                "column 'rho': 'abc' is not a number"},
        BadFile{"trailing_garbage", std::string(kHeader) + "0,0,0.5,0,0,0,1.5x,0.49,-0.1,0.001,0.02,0\n", 2,
                "'1.5x' is not a number"},
        BadFile{"empty_field", std::string(kHeader) + "0,0,0.5,0,0,0,,0.49,-0.1,0.001,0.02,0\n", 2,
                "column 'force': empty field"},
        BadFile{"ragged_short", std::string(kHeader) + kRow + "0,1,0.5,0,0\n", 3, "5 fields, but the header has 12"},
        BadFile{"ragged_long", std::string(kHeader) + "0,0,0.5,0,0,0,1.5,0.49,-0.1,0.001,0.02,0,7\n", 2,
                "13 fields"},
        BadFile{"fractional_step", std::string(kHeader) + "0,0.5,0.5,0,0,0,1.5,0.49,-0.1,0.001,0.02,0\n", 2,
                "column 'step': 0.5 is not a non-negative integer"},
        BadFile{"negative_traj", std::string(kHeader) + "-1,0,0.5,0,0,0,1.5,0.49,-0.1,0.001,0.02,0\n", 2,
                "column 'traj'"},
        BadFile{"huge_number", std::string(kHeader) + "0,0,1e999,0,0,0,1.5,0.49,-0.1,0.001,0.02,0\n", 2,
                "out of the double range"}),
    [](const ::testing::TestParamInfo<BadFile>& param_info) { return std::string(param_info.param.label); });

TEST(PlantsDatasetRead, AcceptsCrLfBlankTrailingLinesAndExtraColumns) {
  const std::string path = temp_path("lenient.csv");
  std::string header = kHeader;
  header.insert(header.size() - 1, ",note");
  std::string row = kRow;
  row.insert(row.size() - 1, ",7");
  std::string text = header + row + row + "\n";
  // CRLF line ends (a file saved on Windows).
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  write_file(path, crlf);
  const Dataset data = read_dataset(path);
  EXPECT_EQ(data.rows, 2u);
  EXPECT_EQ(data.columns.size(), 13u);
  EXPECT_EQ(data.at(1, data.column("note")), 7.0);
  EXPECT_EQ(data.at(0, data.column("rho_dot")), 0.0);
  EXPECT_EQ(data.at(0, data.column("next_theta")), 0.49);
}

// A directory read as an empty file ("empty file: expected a header line"), and a
// byte-order mark made the first column "\xEF\xBB\xBFtraj" ("missing column 'traj'").
TEST(PlantsDatasetRead, ADirectoryIsNamedAndAByteOrderMarkIsSkipped) {
  const std::string dir = temp_path("a_directory.csv");
  std::filesystem::create_directories(dir);
  try {
    read_dataset(dir);
    FAIL() << "a directory was read as a data set";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + ": is a directory, not a file"), std::string::npos) << e.what();
  }
  const std::string path = temp_path("bom.csv");
  write_file(path, "\xEF\xBB\xBF" + std::string(kHeader) + kRow);
  const Dataset data = read_dataset(path);
  EXPECT_EQ(data.rows, 1u);
  EXPECT_EQ(data.column("traj"), 0);
}

TEST(PlantsDatasetRead, MissingFileNamesThePath) {
  try {
    read_dataset("/nonexistent/dir/data.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/data.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace fuzzyrl::plants
