// Golden-format IB files: a strict CSV reader (every field checked, errors name
// line and column) and the replay protocol of ../shared/reference/ib/README.md.
#include "plants/ib/ib_golden.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "plants/input_file.hpp"

namespace fuzzyrl::plants {
namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string strip_cr(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::string where(const std::string& path, std::size_t line, const std::string& column) {
  return path + " line " + std::to_string(line) + " column '" + column + "'";
}

// The whole field must be a number ("nan" included); strtod gives the exact double
// back for the shortest round-trip decimals the files hold.
double parse_number(const std::string& text, const std::string& path, std::size_t line, const std::string& column) {
  if (text.empty()) throw IbFormatError(where(path, line, column) + ": empty field");
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) {
    throw IbFormatError(where(path, line, column) + ": '" + text + "' is not a number");
  }
  if (errno == ERANGE && std::isinf(value)) {
    throw IbFormatError(where(path, line, column) + ": '" + text + "' is out of range");
  }
  return value;
}

// Index of every header name; throws if a required one is missing.
std::map<std::string, std::size_t> header_index(const std::vector<std::string>& header, const std::string& path,
                                                const std::vector<std::string>& required) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (!index.emplace(header[i], i).second) {
      throw IbFormatError(path + " line 1: column '" + header[i] + "' appears twice");
    }
  }
  for (const auto& name : required) {
    if (!index.count(name)) throw IbFormatError(path + " line 1: required column '" + name + "' is missing");
  }
  return index;
}

void compare_row(const IbState& port, const IbGoldenRow& golden, IbReplayReport& report) {
  double vec[kIbStateSize];
  ib_state_to_vector(port, vec);
  const auto& names = ib_golden_state_columns();
  for (std::size_t k = 0; k < names.size(); ++k) {
    double err = std::abs(vec[k] - golden.state[k]);
    if (std::isnan(err)) err = std::numeric_limits<double>::infinity();
    if (err > report.max_abs_err) {
      report.max_abs_err = err;
      report.worst_column = names[k];
      report.worst_step = golden.step;
    }
  }
  ++report.rows;
}

IbReplayReport run_replay(const IbGoldenFile& file, double p0, bool stationary, IbRandom& rng) {
  if (file.rows.empty()) throw IbFormatError(file.path + ": no data rows");
  const IbModel model(stationary);
  IbState state;
  IbReplayReport report;
  model.reset(state, p0, rng);
  compare_row(state, file.rows[0], report);
  for (std::size_t t = 1; t < file.rows.size(); ++t) {
    const auto& a = file.rows[t].action;
    model.step(state, a[0], a[1], a[2], rng);
    compare_row(state, file.rows[t], report);
  }
  return report;
}

}  // namespace

const std::vector<IbDrawColumn>& ib_draw_columns() {
  static const std::vector<IbDrawColumn> columns = {
      {"sp_seq_len", IbDrawKind::kRandInt},   {"sp_seq_u_rate", IbDrawKind::kUniform},
      {"sp_seq_u_zero", IbDrawKind::kUniform}, {"sp_bound_u", IbDrawKind::kUniform},
      {"fat_exp_g", IbDrawKind::kExponential}, {"fat_exp_v", IbDrawKind::kExponential},
      {"fat_unif_g", IbDrawKind::kUniform},    {"fat_unif_v", IbDrawKind::kUniform},
      {"fat_bern_g", IbDrawKind::kBernoulli},  {"fat_bern_v", IbDrawKind::kBernoulli},
      {"fat_normal_alpha", IbDrawKind::kNormal}, {"cost_randn", IbDrawKind::kStdNormal}};
  return columns;
}

const std::vector<std::string>& ib_golden_state_columns() {
  static const std::vector<std::string> columns(ib_state_names().begin(), ib_state_names().end() - 1);
  return columns;
}

bool ib_is_integer_column(const std::string& name) {
  return name == "gs_domain" || name == "gs_sys_response" || name == "gs_phi_idx" || name == "sp_step" ||
         name == "sp_len";
}

IbGoldenFile read_ib_golden(const std::string& path) {
  std::ifstream in;
  try {
    in = open_input_file(path);
  } catch (const std::runtime_error& e) {
    throw IbFormatError(e.what());
  }
  return read_ib_golden(in, path);
}

IbGoldenFile read_ib_golden(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line)) throw IbFormatError(path + " line 1: the file is empty (no header)");
  const auto header = split_csv_line(strip_cr(std::string(without_utf8_bom(line))));

  std::vector<std::string> required = {"step", "a_v", "a_g", "a_h"};
  for (const auto& c : ib_draw_columns()) required.emplace_back(c.name);
  for (const auto& c : ib_golden_state_columns()) required.push_back(c);
  const auto index = header_index(header, path, required);

  IbGoldenFile file;
  file.path = path;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    line = strip_cr(line);
    if (line.empty()) continue;
    const auto fields = split_csv_line(line);
    if (fields.size() != header.size()) {
      throw IbFormatError(path + " line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                          " fields, the header has " + std::to_string(header.size()));
    }
    const auto number = [&](const std::string& name) {
      return parse_number(fields[index.at(name)], path, line_no, name);
    };
    IbGoldenRow row;
    const double step = number("step");
    if (step != static_cast<double>(file.rows.size())) {
      throw IbFormatError(where(path, line_no, "step") + ": expected step " + std::to_string(file.rows.size()) +
                          ", found '" + fields[index.at("step")] + "'");
    }
    row.step = static_cast<long>(step);
    const char* action_names[3] = {"a_v", "a_g", "a_h"};
    for (int i = 0; i < 3; ++i) {
      row.action[i] = number(action_names[i]);
      if (std::isnan(row.action[i])) throw IbFormatError(where(path, line_no, action_names[i]) + ": action is nan");
    }
    for (const auto& c : ib_draw_columns()) row.draws.push_back(number(c.name));
    for (const auto& name : ib_golden_state_columns()) {
      const double x = number(name);
      if (!std::isfinite(x)) throw IbFormatError(where(path, line_no, name) + ": state value must be finite");
      if (ib_is_integer_column(name) && x != std::floor(x)) {
        throw IbFormatError(where(path, line_no, name) + ": '" + fields[index.at(name)] + "' is not an integer");
      }
      row.state.push_back(x);
    }
    file.rows.push_back(std::move(row));
  }
  if (file.rows.empty()) throw IbFormatError(path + ": no data rows after the header");
  return file;
}

std::vector<IbDraw> ib_golden_draws(const IbGoldenFile& file) {
  std::vector<IbDraw> draws;
  const auto& columns = ib_draw_columns();
  for (const auto& row : file.rows) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (!std::isnan(row.draws[k])) draws.push_back({columns[k].kind, row.draws[k], row.step});
    }
  }
  return draws;
}

std::optional<IbManifestEntry> find_ib_manifest_entry(const std::string& manifest_path, const std::string& file_name) {
  std::ifstream in(manifest_path);
  if (!in) return std::nullopt;
  return find_ib_manifest_entry(in, manifest_path, file_name);
}

std::optional<IbManifestEntry> find_ib_manifest_entry(std::istream& in, const std::string& manifest_path,
                                                      const std::string& file_name) {
  std::string line;
  if (!std::getline(in, line)) throw IbFormatError(manifest_path + " line 1: the file is empty (no header)");
  const auto header = split_csv_line(strip_cr(std::string(without_utf8_bom(line))));
  const auto index = header_index(header, manifest_path, {"file", "setpoint_initial", "setpoint_mode", "env_seed"});
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    const auto fields = split_csv_line(strip_cr(line));
    if (fields.size() < header.size()) {
      throw IbFormatError(manifest_path + " line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                          " fields, the header has " + std::to_string(header.size()));
    }
    if (fields[index.at("file")] != file_name) continue;
    IbManifestEntry entry;
    entry.file = file_name;
    entry.setpoint_initial = parse_number(fields[index.at("setpoint_initial")], manifest_path, line_no, "setpoint_initial");
    const std::string& mode = fields[index.at("setpoint_mode")];
    if (mode != "stationary" && mode != "nonstationary") {
      throw IbFormatError(where(manifest_path, line_no, "setpoint_mode") + ": '" + mode +
                          "' is neither 'stationary' nor 'nonstationary'");
    }
    entry.stationary = mode == "stationary";
    const double seed = parse_number(fields[index.at("env_seed")], manifest_path, line_no, "env_seed");
    if (!(seed >= 0 && seed <= 4294967295.0) || seed != std::floor(seed)) {
      throw IbFormatError(where(manifest_path, line_no, "env_seed") + ": not an integer in [0, 2^32)");
    }
    entry.env_seed = static_cast<unsigned long>(seed);
    return entry;
  }
  return std::nullopt;
}

IbReplayReport replay_ib_golden(const IbGoldenFile& file, double p0, bool stationary) {
  IbReplayRandom rng(ib_golden_draws(file));
  IbReplayReport report = run_replay(file, p0, stationary, rng);
  report.draws_left = rng.draws_left();
  return report;
}

IbReplayReport replay_ib_golden_seeded(const IbGoldenFile& file, double p0, bool stationary, std::uint32_t env_seed) {
  IbNumpyRandom rng(env_seed);
  return run_replay(file, p0, stationary, rng);
}

}  // namespace fuzzyrl::plants
