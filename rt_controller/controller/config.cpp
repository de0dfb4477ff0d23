#include "rt_controller/controller/config.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "idl/policy_msg.hpp"
#include "rt_controller/policy/input_file.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::controller {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& reason) {
  throw ConfigError(source + ": " + key + ": " + reason);
}

template <typename T>
T get(const toml::table& t, const std::string& source, const char* key, T fallback) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return fallback;
  if constexpr (std::is_same_v<T, bool>) {
    if (auto v = node->value_exact<bool>()) return *v;
    fail(source, key, "expected true or false");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (auto v = node->value_exact<std::string>()) return *v;
    fail(source, key, "expected a string");
  } else if constexpr (std::is_integral_v<T>) {
    if (auto v = node->value_exact<int64_t>()) {
      if (*v < std::numeric_limits<T>::min() || *v > std::numeric_limits<T>::max()) fail(source, key, "out of range");
      return static_cast<T>(*v);
    }
    fail(source, key, "expected an integer");
  } else {
    if (auto v = node->value<double>()) return *v;  // integers are accepted as numbers
    fail(source, key, "expected a number");
  }
}

std::vector<double> get_numbers(const toml::table& t, const std::string& source, const char* key) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return {};
  const toml::array* arr = node->as_array();
  if (arr == nullptr) fail(source, key, "expected an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    auto v = (*arr)[i].value<double>();
    if (!v) fail(source, std::string(key) + "[" + std::to_string(i) + "]", "expected a number");
    out.push_back(*v);
  }
  return out;
}

}  // namespace

std::optional<Trigger> trigger_from_name(const std::string& name) {
  if (name == "time") return Trigger::kTime;
  if (name == "observation") return Trigger::kObservation;
  return std::nullopt;
}

const char* trigger_name(Trigger trigger) { return trigger == Trigger::kObservation ? "observation" : "time"; }

Trigger parse_trigger(const std::string& name, const std::string& source) {
  const std::optional<Trigger> trigger = trigger_from_name(name);
  if (!trigger) fail(source, "trigger", "must be \"time\" or \"observation\", got \"" + name + "\"");
  return *trigger;
}

ControllerConfig parse_config(const std::string& text, const std::string& source) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw ConfigError(os.str());
  }
  static const std::set<std::string> known{
      "plant",       "rate_hz",  "watchdog_periods", "safe_action", "policy_file",      "domain",
      "history",     "publish_every_cycle", "bumpless_max_step", "bumpless_actions", "lock_memory",
      "priority",    "cpu",      "io_cpu",           "transport", "action_reliable",   "status_rate_hz",   "seconds",
      "trigger"};
  for (const auto& [key, node] : t) {
    if (!known.contains(std::string(key.str()))) fail(source, std::string(key.str()), "unknown key");
  }
  ControllerConfig c;
  c.plant = get(t, source, "plant", c.plant);
  c.rate_hz = get(t, source, "rate_hz", c.rate_hz);
  const std::string trigger = get(t, source, "trigger", std::string(trigger_name(c.trigger)));
  c.trigger = parse_trigger(trigger, source);
  c.watchdog_periods = get(t, source, "watchdog_periods", c.watchdog_periods);
  c.safe_action = get_numbers(t, source, "safe_action");
  c.policy_file = get(t, source, "policy_file", c.policy_file);
  c.domain = get(t, source, "domain", c.domain);
  c.history = get(t, source, "history", c.history);
  c.publish_every_cycle = get(t, source, "publish_every_cycle", c.publish_every_cycle);
  c.bumpless_max_step = get(t, source, "bumpless_max_step", c.bumpless_max_step);
  c.bumpless_actions = get(t, source, "bumpless_actions", c.bumpless_actions);
  c.lock_memory = get(t, source, "lock_memory", c.lock_memory);
  c.priority = get(t, source, "priority", c.priority);
  c.cpu = get(t, source, "cpu", c.cpu);
  c.io_cpu = get(t, source, "io_cpu", c.io_cpu);
  c.transport = get(t, source, "transport", c.transport);
  c.action_reliable = get(t, source, "action_reliable", c.action_reliable);
  c.status_rate_hz = get(t, source, "status_rate_hz", c.status_rate_hz);
  c.seconds = get(t, source, "seconds", c.seconds);
  check_config(c, source);
  return c;
}

ControllerConfig load_config(const std::string& path) {
  std::ifstream in;
  try {
    in = policy::open_input_file(path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(std::string(e.what()) + " (the controller config)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path);
}

void check_config(const ControllerConfig& c, const std::string& source) {
  const policy::PlantSpec* spec = policy::find_plant_spec(c.plant);
  if (spec == nullptr) fail(source, "plant", "unknown plant '" + c.plant + "' (cartpole, ib or mountaincar)");
  try {
    (void)dds::plant_id(c.plant);  // the samples' plant id: a plant without one would drop every observation
  } catch (const std::invalid_argument& e) {
    fail(source, "plant", e.what());
  }
  if (!std::isfinite(c.rate_hz) || c.rate_hz <= 0.0 || c.rate_hz > 20000.0) {
    fail(source, "rate_hz", "must be in (0, 20000], got " + std::to_string(c.rate_hz));
  }
  if (c.watchdog_periods < 1) fail(source, "watchdog_periods", "must be >= 1");
  if (!c.safe_action.empty() && c.safe_action.size() != spec->actions.size()) {
    fail(source, "safe_action", "has " + std::to_string(c.safe_action.size()) + " values, plant '" + c.plant +
                                    "' has " + std::to_string(spec->actions.size()) + " actions");
  }
  for (std::size_t i = 0; i < c.safe_action.size(); ++i) {
    const auto& a = spec->actions[i];
    if (!std::isfinite(c.safe_action[i]) || c.safe_action[i] < a.low || c.safe_action[i] > a.high) {
      fail(source, "safe_action[" + std::to_string(i) + "]",
           "outside the " + a.name + " range [" + std::to_string(a.low) + ", " + std::to_string(a.high) + "]");
    }
  }
  if (c.domain < 0 || c.domain > 232) fail(source, "domain", "must be in 0..232");
  if (c.history < 0 || c.history > spec->history) {
    fail(source, "history", "must be in 0.." + std::to_string(spec->history) + " for plant '" + c.plant + "'");
  }
  if (!std::isfinite(c.bumpless_max_step) || c.bumpless_max_step < 0.0) fail(source, "bumpless_max_step", "must be >= 0");
  if (c.bumpless_actions < 0) fail(source, "bumpless_actions", "must be >= 0");
  if (c.priority < 0 || c.priority > 99) fail(source, "priority", "must be in 0..99 (0: normal scheduling)");
  if (c.cpu < -1 || c.io_cpu < -1) fail(source, c.cpu < -1 ? "cpu" : "io_cpu", "must be -1 or a CPU number");
  if (c.transport != "default" && c.transport != "shm" && c.transport != "udp") {
    fail(source, "transport", "must be \"default\", \"shm\" or \"udp\", got \"" + c.transport + "\"");
  }
  if (!std::isfinite(c.status_rate_hz) || c.status_rate_hz <= 0.0 || c.status_rate_hz > 1000.0) {
    fail(source, "status_rate_hz", "must be in (0, 1000]");
  }
  if (!std::isfinite(c.seconds) || c.seconds < 0.0) fail(source, "seconds", "must be >= 0");
}

}  // namespace fuzzyrl::controller
