#include "hil/scenario.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "plants/plant.hpp"
#include "plants/registry.hpp"
#include "rt_controller/policy/input_file.hpp"

namespace fuzzyrl::hil {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& reason) {
  throw ScenarioError(source + ": " + key + ": " + reason);
}

// Keys of `t` must be in `known`; `prefix` names the table in messages.
void check_keys(const toml::table& t, const std::set<std::string>& known, const std::string& source,
                const std::string& prefix) {
  for (const auto& [key, node] : t) {
    const std::string k(key.str());
    if (!known.contains(k)) fail(source, prefix + k, "unknown key");
  }
}

double number(const toml::table& t, const char* key, double fallback, const std::string& source,
              const std::string& prefix, double min = -std::numeric_limits<double>::infinity()) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  auto v = n->value<double>();
  if (!v) fail(source, prefix + key, "expected a number");
  if (!std::isfinite(*v) || *v < min) fail(source, prefix + key, "must be a finite number >= " + std::to_string(min));
  return *v;
}

std::uint64_t count(const toml::table& t, const char* key, std::uint64_t fallback, const std::string& source,
                    const std::string& prefix, std::uint64_t min = 0) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  auto v = n->value_exact<std::int64_t>();
  if (!v) fail(source, prefix + key, "expected an integer");
  if (*v < static_cast<std::int64_t>(min)) fail(source, prefix + key, "must be >= " + std::to_string(min));
  return static_cast<std::uint64_t>(*v);
}

std::string text(const toml::table& t, const char* key, const std::string& fallback, const std::string& source,
                 const std::string& prefix) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  auto v = n->value_exact<std::string>();
  if (!v) fail(source, prefix + key, "expected a string");
  return *v;
}

bool flag(const toml::table& t, const char* key, bool fallback, const std::string& source, const std::string& prefix) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  auto v = n->value_exact<bool>();
  if (!v) fail(source, prefix + key, "expected true or false");
  return *v;
}

const toml::table* subtable(const toml::table& t, const char* key, const std::string& source,
                            const std::string& prefix) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) fail(source, prefix + key, "expected a table");
  return n->as_table();
}

void read_window(const toml::table& faults, const char* key, FaultWindow& w, const std::string& source) {
  const std::string prefix = std::string("faults.") + key + ".";
  const toml::table* t = subtable(faults, key, source, "faults.");
  if (t == nullptr) return;
  check_keys(*t, {"rate", "from_step", "until_step", "delay"}, source, prefix);
  w.rate = number(*t, "rate", 1.0, source, prefix, 0.0);
  if (w.rate > 1.0) fail(source, prefix + "rate", "must be in [0, 1]");
  w.from_step = count(*t, "from_step", w.from_step, source, prefix);
  w.until_step = count(*t, "until_step", w.until_step, source, prefix);
  if (w.until_step <= w.from_step) fail(source, prefix + "until_step", "must be after from_step");
}

void read_process_fault(const toml::table& faults, const char* key, ProcessFault& f, const std::string& source) {
  const std::string prefix = std::string("faults.") + key + ".";
  const toml::table* t = subtable(faults, key, source, "faults.");
  if (t == nullptr) return;
  check_keys(*t, {"at", "down"}, source, prefix);
  f.enabled = true;
  f.at_s = number(*t, "at", f.at_s, source, prefix, 0.0);
  f.down_s = number(*t, "down", f.down_s, source, prefix, 0.0);
}

void read_faults(const toml::table& t, Scenario& s) {
  const std::string& src = s.source;
  check_keys(t,
             {"seed", "delay", "jitter", "drop", "duplicate", "reorder", "nan", "stuck", "plant_restart",
              "controller_restart", "invalid_policy"},
             src, "faults.");
  auto& f = s.faults;
  f.seed = count(t, "seed", f.seed, src, "faults.");
  f.delay_s = number(t, "delay", 0.0, src, "faults.", 0.0);
  f.jitter_s = number(t, "jitter", 0.0, src, "faults.", 0.0);
  read_window(t, "drop", f.drop, src);
  read_window(t, "duplicate", f.duplicate, src);
  read_window(t, "reorder", f.reorder, src);
  read_window(t, "nan", f.nan, src);
  if (const auto* r = subtable(t, "reorder", src, "faults.")) {
    f.reorder_delay_s = number(*r, "delay", 0.05, src, "faults.reorder.", 0.0);
  }
  if (const auto* st = subtable(t, "stuck", src, "faults.")) {
    check_keys(*st, {"from_step", "until_step"}, src, "faults.stuck.");
    f.stuck_enabled = true;
    f.stuck.from_step = count(*st, "from_step", 0, src, "faults.stuck.");
    f.stuck.until_step = count(*st, "until_step", f.stuck.until_step, src, "faults.stuck.");
    if (f.stuck.until_step <= f.stuck.from_step) fail(src, "faults.stuck.until_step", "must be after from_step");
  }
  read_process_fault(t, "plant_restart", s.plant_restart, src);
  read_process_fault(t, "controller_restart", s.controller_restart, src);
  if (const auto* ip = subtable(t, "invalid_policy", src, "faults.")) {
    check_keys(*ip, {"at", "kind"}, src, "faults.invalid_policy.");
    s.invalid_policy.enabled = true;
    s.invalid_policy.at_s = number(*ip, "at", 0.0, src, "faults.invalid_policy.", 0.0);
    s.invalid_policy.kind = text(*ip, "kind", s.invalid_policy.kind, src, "faults.invalid_policy.");
    static const std::set<std::string> kinds{"nan_sigma", "wrong_plant", "old_version", "unknown_input"};
    if (!kinds.contains(s.invalid_policy.kind)) {
      fail(src, "faults.invalid_policy.kind",
           "'" + s.invalid_policy.kind + "' is not one of nan_sigma, wrong_plant, old_version, unknown_input");
    }
  }
}

std::vector<std::vector<double>> read_states(const toml::table& t, const std::string& source) {
  std::vector<std::vector<double>> out;
  const toml::node* n = t.get("start_states");
  if (n == nullptr) return out;
  const toml::array* arr = n->as_array();
  if (arr == nullptr) fail(source, "start_states", "expected an array of arrays of numbers");
  // Each state goes to the plant node as one command-line argument: 100,000 of them
  // exceeded the kernel's argument space (E2BIG) and the run failed with an empty log.
  constexpr std::size_t kMaxStartStates = 1000;
  if (arr->size() > kMaxStartStates) {
    fail(source, "start_states", std::to_string(arr->size()) + " states exceed the limit of " +
                                     std::to_string(kMaxStartStates) + " (they are cycled per episode; split a longer list over several scenarios)");
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::array* row = (*arr)[i].as_array();
    const std::string key = "start_states[" + std::to_string(i) + "]";
    if (row == nullptr) fail(source, key, "expected an array of numbers");
    std::vector<double> state;
    for (std::size_t j = 0; j < row->size(); ++j) {
      auto v = (*row)[j].value<double>();
      if (!v || !std::isfinite(*v)) fail(source, key + "[" + std::to_string(j) + "]", "expected a finite number");
      state.push_back(*v);
    }
    out.push_back(std::move(state));
  }
  return out;
}

// A start state the plant can hold: the cart-pole's full state is its observation, so
// each value lies in the observation's range; the IB's latent state has no ranges of
// its own, so its values are bounded by kLatentBound (far above any the benchmark
// reaches). A state of 1e308 ran and reported "ok".
void check_start_states(const Scenario& s, const std::string& source) {
  constexpr double kLatentBound = 1e6;
  const auto plant = plants::make_plant(s.plant.name);
  const bool observed = plant->full_state_names() == plant->observation_names();
  for (std::size_t i = 0; i < s.start_states.size(); ++i) {
    for (std::size_t j = 0; j < s.start_states[i].size(); ++j) {
      const double v = s.start_states[i][j];
      const std::string key = "start_states[" + std::to_string(i) + "][" + std::to_string(j) + "]";
      if (observed && j < plant->observation_ranges().size()) {
        const auto& r = plant->observation_ranges()[j];
        if (v < r.low || v > r.high) {
          std::ostringstream os;
          os << v << " is outside " << plant->observation_names()[j] << "'s range [" << r.low << ", " << r.high << "]";
          fail(source, key, os.str());
        }
      } else if (std::abs(v) > kLatentBound) {
        std::ostringstream os;
        os << v << " exceeds " << kLatentBound << " in magnitude (no " << s.plant.name << " state holds that)";
        fail(source, key, os.str());
      }
    }
  }
}

// The run folder is named after the scenario: a name that is a path ("../../escaped")
// would put it outside the runs folder.
void check_name(const std::string& name, const std::string& source) {
  const bool path_like = name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
                         name == "." || name == ".." || name.find("..") == 0;
  if (name.empty() || path_like) {
    fail(source, "name", "'" + name + "' must be a plain name (no '/', not starting with '..'): it names the run folder");
  }
}

}  // namespace

Scenario parse_scenario(const std::string& content, const std::string& source, const std::string& base_dir) {
  toml::table t;
  try {
    t = toml::parse(content, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw ScenarioError(os.str());
  }
  Scenario s;
  s.source = source;
  check_keys(t,
             {"name", "plant", "mode", "period", "steps", "episodes", "duration", "seed", "policy", "start_states",
              "start_from", "discovery_timeout", "timeout", "verify_lockstep", "compare_lockstep", "episode_start", "ib",
              "controller", "faults", "shadow"},
             source, "");
  s.name = text(t, "name", s.name, source, "");
  check_name(s.name, source);
  s.plant.name = text(t, "plant", "", source, "");
  if (plants::find_plant_info(s.plant.name) == nullptr) {
    fail(source, "plant", "must be one of " + plants::known_plant_names() + ", got \"" + s.plant.name + "\"");
  }
  try {
    s.mode = parse_mode(text(t, "mode", "lockstep", source, ""));
  } catch (const std::invalid_argument& e) {
    fail(source, "mode", e.what());
  }
  s.period_s = number(t, "period", 0.0, source, "", 0.0);
  s.steps = count(t, "steps", s.steps, source, "", 1);
  s.episodes = count(t, "episodes", s.episodes, source, "", 1);
  s.duration_s = number(t, "duration", 0.0, source, "", 0.0);
  s.seed = count(t, "seed", s.seed, source, "");
  const std::string policy = text(t, "policy", "", source, "");
  if (policy.empty()) fail(source, "policy", "missing: the policy file the controller runs");
  s.policy_path = policy.front() == '/' || base_dir.empty() ? policy : base_dir + "/" + policy;
  s.start_states = read_states(t, source);
  check_start_states(s, source);
  s.start_from = text(t, "start_from", "", source, "");
  if (!s.start_from.empty() && !s.start_states.empty()) fail(source, "start_from", "give start_states or start_from, not both");
  if (!s.start_from.empty() && s.start_from.front() != '/' && !base_dir.empty()) s.start_from = base_dir + "/" + s.start_from;
  s.discovery_timeout_s = number(t, "discovery_timeout", s.discovery_timeout_s, source, "", 0.1);
  s.timeout_s = number(t, "timeout", s.timeout_s, source, "", 1.0);
  s.verify_lockstep = flag(t, "verify_lockstep", false, source, "");
  if (s.verify_lockstep && s.mode != Mode::kLockstep) fail(source, "verify_lockstep", "needs mode = \"lockstep\"");
  s.compare_lockstep = flag(t, "compare_lockstep", false, source, "");
  const std::string episode_start = text(t, "episode_start", "", source, "");
  if (!episode_start.empty() && episode_start != "command" && episode_start != "plant") {
    fail(source, "episode_start", "must be \"command\" or \"plant\", got \"" + episode_start + "\"");
  }
  if (const auto* ib = subtable(t, "ib", source, "")) {
    check_keys(*ib, {"setpoint", "stationary"}, source, "ib.");
    s.plant.ib_setpoint = number(*ib, "setpoint", s.plant.ib_setpoint, source, "ib.", 0.0);
    if (s.plant.ib_setpoint > 100) fail(source, "ib.setpoint", "must be in [0, 100]");
    s.plant.ib_stationary = flag(*ib, "stationary", true, source, "ib.");
  }
  if (const auto* c = subtable(t, "controller", source, "")) {
    for (const char* k : {"plant", "domain", "seconds", "policy_file"}) {
      if (c->contains(k)) fail(source, std::string("controller.") + k, "is set by the runner; remove it");
    }
    s.controller_rate_hz = number(*c, "rate_hz", s.controller_rate_hz, source, "controller.", 1e-3);
    // Checked before the narrowing: 4294967296 was read as 0 (the controller refuses it).
    const std::uint64_t watchdog = count(*c, "watchdog_periods", 50, source, "controller.", 1);
    if (watchdog > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      fail(source, "controller.watchdog_periods",
           std::to_string(watchdog) + " exceeds " + std::to_string(std::numeric_limits<int>::max()));
    }
    s.watchdog_periods = static_cast<int>(watchdog);
    std::ostringstream os;
    os << *c;
    s.controller_toml = os.str();
  }
  if (const auto* f = subtable(t, "faults", source, "")) read_faults(*f, s);
  if (const auto* sh = subtable(t, "shadow", source, "")) {
    check_keys(*sh, {"at", "policy", "promote", "cycles", "seconds", "max_diff", "max_p99", "timeout"}, source, "shadow.");
    ShadowPhase& p = s.shadow;
    p.enabled = true;
    p.at_s = number(*sh, "at", p.at_s, source, "shadow.", 0.0);
    const std::string file = text(*sh, "policy", "", source, "shadow.");
    if (!file.empty()) p.policy_path = file.front() == '/' || base_dir.empty() ? file : base_dir + "/" + file;
    p.promote = flag(*sh, "promote", true, source, "shadow.");
    p.criteria.min_cycles = count(*sh, "cycles", p.criteria.min_cycles, source, "shadow.");
    p.criteria.min_seconds = number(*sh, "seconds", p.criteria.min_seconds, source, "shadow.", 0.0);
    p.criteria.max_mean_diff = number(*sh, "max_diff", p.criteria.max_mean_diff, source, "shadow.", 0.0);
    p.criteria.max_p99_diff = number(*sh, "max_p99", p.criteria.max_p99_diff, source, "shadow.", 0.0);
    p.criteria.run_timeout_s = number(*sh, "timeout", p.criteria.run_timeout_s, source, "shadow.", 0.1);
    try {
      dds::check_shadow_criteria(p.criteria);
    } catch (const std::invalid_argument& e) {
      fail(source, "shadow", e.what());
    }
    if (s.verify_lockstep && p.promote && !p.policy_path.empty()) {
      fail(source, "shadow.policy",
           "verify_lockstep compares with the scenario policy: a promoted shadow must carry its rules (omit shadow.policy)");
    }
  }
  // A reset command carries at most kCommandStateSize values (idl PlantCommand.state);
  // a restarted plant node would wait for commands the runner already sent.
  constexpr std::size_t kCommandStateSize = 8;
  bool fits = plants::shared_plant(s.plant.name).full_state_size() <= kCommandStateSize || s.start_from.empty();
  for (const auto& st : s.start_states) fits = fits && st.size() <= kCommandStateSize;
  if (episode_start == "command" && !fits) {
    fail(source, "episode_start", "\"command\" cannot carry a start state of more than 8 values; use \"plant\"");
  }
  if (episode_start == "command" && s.plant_restart.enabled) {
    fail(source, "episode_start", "\"command\" does not work with faults.plant_restart; use \"plant\"");
  }
  s.episodes_on_command = episode_start.empty() ? fits && !s.plant_restart.enabled : episode_start == "command";
  try {
    s.faults.validate();
  } catch (const std::invalid_argument& e) {
    fail(source, "faults", e.what());
  }
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in;
  try {
    in = policy::open_input_file(path);
  } catch (const std::runtime_error& e) {
    throw ScenarioError(std::string(e.what()) + " (the scenario file)");
  }
  std::ostringstream content;
  content << in.rdbuf();
  const auto slash = path.rfind('/');
  return parse_scenario(content.str(), path, slash == std::string::npos ? "." : path.substr(0, slash));
}

}  // namespace fuzzyrl::hil
