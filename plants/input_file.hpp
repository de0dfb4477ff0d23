#pragma once
// Opening a file of outside input (policy, data set, model, configuration, scenario)
// with the errors a user needs: a directory is "is a directory, not a file" (an
// ifstream opens a directory on Linux and reads nothing, which readers reported as an
// empty or truncated file), and a UTF-8 byte-order mark, which some editors write, is
// skipped rather than read as part of the first field.
//
// plants/ has its own copy of rt_controller/policy/input_file.hpp: the plants are the
// bottom layer and include nothing else of ours (tools/check-layers).
//
// Header-only, no state; any thread.
#include <filesystem>
#include <fstream>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fuzzyrl::plants {

// Throws std::runtime_error "PATH: is a directory, not a file" or "PATH: cannot open
// the file". The stream is positioned after a byte-order mark, if any.
inline std::ifstream open_input_file(const std::string& path, std::ios::openmode mode = std::ios::in) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory, not a file");
  std::ifstream in(path, mode);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  char bom[3] = {};
  in.read(bom, 3);
  if (!(in.gcount() == 3 && bom[0] == '\xEF' && bom[1] == '\xBB' && bom[2] == '\xBF')) {
    in.clear();
    in.seekg(0);
  }
  return in;
}

// `text` without a leading UTF-8 byte-order mark.
inline std::string_view without_utf8_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

}  // namespace fuzzyrl::policy
