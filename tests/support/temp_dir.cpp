#include "tests/support/temp_dir.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <system_error>

namespace fuzzyrl::test_support {
namespace {
std::filesystem::path name_for(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("fuzzyrl_" + name + "_" + std::to_string(::getpid()));
}
}  // namespace

TempDir::TempDir(const std::string& name) : path_(name_for(name)) {
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;  // never throw from a destructor; a leftover folder is harmless
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path process_temp_dir(const std::string& name) {
  auto dir = name_for(name);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace fuzzyrl::test_support
