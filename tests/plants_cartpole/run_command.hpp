#pragma once
// Runs a shell command and captures its exit code, stdout and stderr (test-only;
// used by the CLI tests of plants_cartpole and plants_dataset).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fuzzyrl::plants::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A per-process scratch folder (ctest runs test processes in parallel).
inline std::string scratch_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("fuzzyrl_plants_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline CommandResult run_command(const std::string& command) {
  const std::string out_path = scratch_path("stdout.txt"), err_path = scratch_path("stderr.txt");
  const std::string full = command + " >" + out_path + " 2>" + err_path;
  const int status = std::system(full.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  return result;
}

}  // namespace fuzzyrl::plants::testing
