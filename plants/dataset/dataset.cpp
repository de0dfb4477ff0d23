// Data set generation (parallel over trajectories, output in trajectory order) and
// the strict CSV reader.
#include "plants/dataset/dataset.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <exception>
#include <fstream>
#include <istream>
#include <span>
#include <ostream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <utility>

#include "plants/ib/ib_plant.hpp"
#include "plants/input_file.hpp"
#include "plants/random.hpp"
#include "plants/registry.hpp"

namespace fuzzyrl::plants {
namespace {

// Independent seeds for trajectory k (and for its parts) that do not depend on which
// thread runs it.
std::uint64_t derive_seed(std::uint64_t master, std::uint64_t k) { return splitmix64_nth(master, k); }

// A splitmix64 stream for the random actions: tiny, fast, identical everywhere.
class ActionStream {
 public:
  explicit ActionStream(std::uint64_t seed) : stream_(seed) {}
  // Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * unit_from_bits(stream_.next()); }

 private:
  SplitMix64Stream stream_;
};

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round-trip
  out.append(buffer, end);
}

void append_integer(std::string& out, long value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, end);
}

// Appends ",v1,v2,..." to a row.
void append_values(std::string& out, std::span<const double> values) {
  for (double v : values) {
    out.push_back(',');
    append_number(out, v);
  }
}

bool has_full_state_columns(const Plant& plant) { return plant.full_state_names() != plant.observation_names(); }

// Setpoints are an IB notion: one plant per setpoint (IbConfig, stationary mode).
std::unique_ptr<Plant> make_plant_at_setpoint(const std::string& name, double setpoint) {
  if (name == "ib") {
    IbConfig config;
    config.setpoint = setpoint;
    return make_ib_plant(config);
  }
  throw std::invalid_argument("dataset: setpoints apply only to plant 'ib', not '" + name + "'");
}

void validate(const DatasetConfig& config) {
  if (config.trajectories < 1) {
    throw std::invalid_argument("dataset: trajectories must be >= 1, got " + std::to_string(config.trajectories));
  }
  if (config.steps < 1) throw std::invalid_argument("dataset: steps must be >= 1, got " + std::to_string(config.steps));
  if (!config.setpoints.empty() && config.per_setpoint < 1) {
    throw std::invalid_argument("dataset: per_setpoint must be >= 1, got " + std::to_string(config.per_setpoint));
  }
  if (config.threads < 0) throw std::invalid_argument("dataset: threads must be >= 0, got " + std::to_string(config.threads));
  for (double sp : config.setpoints) {
    if (!std::isfinite(sp)) throw std::invalid_argument("dataset: setpoint is not finite: " + std::to_string(sp));
  }
}

// The plants a data set uses: one per setpoint (or the single default plant).
struct PlantSet {
  std::vector<std::unique_ptr<Plant>> plants;
  int per_setpoint = 1;
  const Plant& for_trajectory(int t) const {
    return *plants[static_cast<std::size_t>(t / per_setpoint) % plants.size()];
  }
};

PlantSet make_plants(const DatasetConfig& config) {
  PlantSet set;
  if (config.setpoints.empty()) {
    set.plants.push_back(make_plant(config.plant));
  } else {
    for (double sp : config.setpoints) set.plants.push_back(make_plant_at_setpoint(config.plant, sp));
    set.per_setpoint = config.per_setpoint;
  }
  return set;
}

// Simulates trajectory `t` and appends its CSV rows to `out`.
void write_trajectory(const Plant& plant, const DatasetConfig& config, int t, std::string& out) {
  const std::uint64_t traj_seed = derive_seed(config.seed, static_cast<std::uint64_t>(t));
  auto state = plant.make_state();
  plant.reset(*state, derive_seed(traj_seed, 0));
  ActionStream actions(derive_seed(traj_seed, 1));

  const std::size_t n_obs = plant.observation_names().size();
  const std::size_t n_act = plant.action_names().size();
  const bool with_full = has_full_state_columns(plant);
  std::vector<double> obs(n_obs), next(n_obs), action(n_act), full(plant.full_state_size());
  const auto& ranges = plant.action_ranges();
  plant.observe(*state, obs);
  for (int step = 0; step < config.steps; ++step) {
    if (with_full) plant.get_full_state(*state, full);
    for (std::size_t a = 0; a < n_act; ++a) action[a] = actions.uniform(ranges[a].low, ranges[a].high);
    const StepResult result = plant.step(*state, action, next);
    if (result.status != StepStatus::kOk) {
      throw std::runtime_error("dataset: plant refused a generated action at trajectory " + std::to_string(t) +
                               " step " + std::to_string(step));
    }
    append_integer(out, t);
    out.push_back(',');
    append_integer(out, step);
    append_values(out, obs);
    append_values(out, action);
    append_values(out, next);
    const double reward = result.reward;
    append_values(out, std::span<const double>(&reward, 1));
    if (with_full) append_values(out, full);
    out.push_back('\n');
    std::swap(obs, next);
  }
}

// Generates trajectories [first, last) on `threads` workers into `chunks`
// (chunks[t - first]); rethrows the first worker exception.
void generate_batch(const PlantSet& plants, const DatasetConfig& config, int first, int last, int threads,
                    std::vector<std::string>& chunks) {
  std::atomic<int> next{first};
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  auto work = [&] {
    for (int t = next++; t < last && !failed; t = next++) {
      try {
        write_trajectory(plants.for_trajectory(t), config, t, chunks[static_cast<std::size_t>(t - first)]);
      } catch (...) {
        if (!failed.exchange(true)) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> workers;
  for (int i = 1; i < threads; ++i) workers.emplace_back(work);
  work();  // the calling thread works too
  for (auto& w : workers) w.join();
  if (error) std::rethrow_exception(error);
}

std::string join_header(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) line.push_back(',');
    line += columns[i];
  }
  line.push_back('\n');
  return line;
}

}  // namespace

DatasetConfig paper_dataset_config(const std::string& plant) {
  const PlantInfo* info = find_plant_info(plant);
  if (info == nullptr) throw std::invalid_argument("dataset: unknown plant '" + plant + "' (known: " + known_plant_names() + ")");
  return info->paper_dataset;
}

std::vector<std::string> dataset_columns(const Plant& plant) {
  std::vector<std::string> columns{"traj", "step"};
  for (const auto& n : plant.observation_names()) columns.push_back(n);
  for (const auto& n : plant.action_names()) columns.push_back(n);
  for (const auto& n : plant.observation_names()) columns.push_back("next_" + n);
  columns.push_back("reward");
  if (has_full_state_columns(plant)) {
    for (const auto& n : plant.full_state_names()) columns.push_back("full_" + n);
  }
  return columns;
}

void generate_dataset(const DatasetConfig& config, std::ostream& csv,
                      const std::function<void(double fraction)>& progress) {
  validate(config);
  const PlantSet plants = make_plants(config);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::min(config.threads > 0 ? config.threads : hardware, config.trajectories);

  csv << join_header(dataset_columns(*plants.plants.front()));
  // Batches bound the memory held for in-order output; a few trajectories per
  // worker keeps the threads busy.
  const int batch = std::max(1, threads * 4);
  std::vector<std::string> chunks(static_cast<std::size_t>(batch));
  for (int first = 0; first < config.trajectories; first += batch) {
    const int last = std::min(config.trajectories, first + batch);
    for (auto& c : chunks) c.clear();
    generate_batch(plants, config, first, last, threads, chunks);
    for (int t = first; t < last; ++t) csv << chunks[static_cast<std::size_t>(t - first)];
    if (!csv) throw std::runtime_error("dataset: writing the CSV failed after trajectory " + std::to_string(last - 1));
    if (progress) progress(static_cast<double>(last) / config.trajectories);
  }
  csv.flush();
  if (!csv) throw std::runtime_error("dataset: writing the CSV failed");
}

// ---------------------------------------------------------------------------
// Reading

int Dataset::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

namespace {

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& reason) {
  throw std::runtime_error(name + ":" + std::to_string(line) + ": " + reason);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// The known plants' column layouts, for identifying a file by its header.
struct KnownLayout {
  std::string plant;
  std::vector<std::string> columns;
  std::string first_observation, first_action;
};

std::vector<KnownLayout> known_layouts() {
  std::vector<KnownLayout> layouts;
  for (const PlantInfo& info : plant_registry()) {
    const auto plant = info.make();
    layouts.push_back({info.name, dataset_columns(*plant), plant->observation_names().front(),
                       plant->action_names().front()});
  }
  return layouts;
}

const KnownLayout& identify(const std::vector<std::string>& header, const std::vector<KnownLayout>& layouts,
                            const std::string& name) {
  auto has = [&](const std::string& col) { return std::find(header.begin(), header.end(), col) != header.end(); };
  for (const auto& layout : layouts) {
    if (has(layout.first_observation) && has(layout.first_action)) return layout;
  }
  std::string known;
  for (const auto& layout : layouts) {
    known += (known.empty() ? "" : "; ") + layout.plant + " (" + layout.first_observation + ", ..., " +
             layout.first_action + ", ...)";
  }
  fail(name, 1, "unknown plant: the columns match no known plant layout (" + known + ")");
}

void check_header(const std::vector<std::string>& header, const KnownLayout& layout, const std::string& name) {
  std::unordered_map<std::string, int> seen;
  for (const auto& col : header) {
    if (col.empty()) fail(name, 1, "empty column name");
    if (seen[col]++) fail(name, 1, "duplicate column '" + col + "'");
  }
  for (const auto& col : layout.columns) {
    if (!seen.count(col)) fail(name, 1, "missing column '" + col + "' (a " + layout.plant + " data set needs it)");
  }
}

double parse_field(std::string_view field, const std::string& column, const std::string& name, std::size_t line) {
  if (field.empty()) fail(name, line, "column '" + column + "': empty field");
  std::string_view digits = field;
  if (digits.front() == '+') digits.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) {
    fail(name, line, "column '" + column + "': '" + std::string(field) + "' is out of the double range");
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    fail(name, line, "column '" + column + "': '" + std::string(field) + "' is not a number");
  }
  if (!std::isfinite(value)) fail(name, line, "column '" + column + "': '" + std::string(field) + "' is not finite");
  return value;
}

}  // namespace

Dataset read_dataset(std::istream& in, const std::string& name) {
  std::string line;
  if (!std::getline(in, line)) fail(name, 1, "empty file: expected a header line");
  line = std::string(without_utf8_bom(line));
  Dataset data;
  for (auto field : split(line)) data.columns.emplace_back(field);
  const std::vector<KnownLayout> layouts = known_layouts();
  const KnownLayout& layout = identify(data.columns, layouts, name);
  check_header(data.columns, layout, name);
  data.plant = layout.plant;
  const int traj_col = data.column("traj");
  const int step_col = data.column("step");

  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;  // blank lines (e.g. a trailing one) carry no row
    const auto fields = split(line);
    if (fields.size() != data.columns.size()) {
      fail(name, line_no, std::to_string(fields.size()) + " fields, but the header has " +
                              std::to_string(data.columns.size()));
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      data.values.push_back(parse_field(fields[c], data.columns[c], name, line_no));
    }
    for (int c : {traj_col, step_col}) {
      const double v = data.values[data.values.size() - data.columns.size() + static_cast<std::size_t>(c)];
      if (v < 0 || v != std::floor(v)) {
        fail(name, line_no, "column '" + data.columns[static_cast<std::size_t>(c)] + "': " + std::string(fields[static_cast<std::size_t>(c)]) +
                                " is not a non-negative integer");
      }
    }
    ++data.rows;
  }
  if (in.bad()) fail(name, line_no, "read error");
  if (data.rows == 0) fail(name, line_no, "too few rows: no data rows after the header (need at least 1)");
  return data;
}

Dataset read_dataset(const std::string& path) {
  std::ifstream in = open_input_file(path);
  return read_dataset(in, path);
}

}  // namespace fuzzyrl::plants
