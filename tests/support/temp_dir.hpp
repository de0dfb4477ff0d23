#pragma once
// Temporary folders and files of the tests (ctest runs test processes in parallel:
// every name carries the process id).
#include <filesystem>
#include <string>

namespace fuzzyrl::test_support {

// A fresh, empty folder temp_directory_path()/fuzzyrl_<name>_<pid>, made (emptied if it
// was left over) at construction and removed with everything in it at destruction.
// `name` makes it unique among the folders of one process.
class TempDir {
 public:
  explicit TempDir(const std::string& name);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // path()/name as a string (a file or folder inside, not created).
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// temp_directory_path()/fuzzyrl_<name>_<pid>, created if missing and kept (for folders
// shared by a whole test binary; the caller removes it, e.g. in a gtest environment).
std::filesystem::path process_temp_dir(const std::string& name);

// The whole content of a file; empty if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace fuzzyrl::test_support
