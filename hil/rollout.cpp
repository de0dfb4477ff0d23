#include "hil/rollout.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "hil/recorder.hpp"
#include "rt_controller/policy/observation_window.hpp"
#include "rt_controller/policy/compiled_policy.hpp"

namespace fuzzyrl::hil {

std::vector<StepRecord> reference_rollout(const RolloutSpec& spec, const policy::Policy& pol) {
  auto plant = make_hil_plant(spec.plant);
  const policy::PlantSpec* pspec = policy::find_plant_spec(spec.plant.name);
  if (pspec == nullptr) throw std::invalid_argument("no policy spec for plant '" + spec.plant.name + "'");
  const auto compiled = policy::CompiledPolicy::compile(pol, *pspec);
  const std::size_t n_obs = plant->observation_names().size();
  const std::size_t depth = spec.history > 0 ? static_cast<std::size_t>(spec.history)
                                             : static_cast<std::size_t>(pspec->history);
  policy::ObservationWindow window(n_obs, depth, pspec->inputs.size());
  auto state = plant->make_state();
  std::vector<double> obs(n_obs), action(compiled.action_count());
  std::vector<StepRecord> out;
  for (std::uint64_t e = 0; e < spec.episodes; ++e) {
    start_episode(*plant, *state, spec.start_states, spec.seed, e);
    plant->observe(*state, obs);
    window.reset();
    window.push(obs);
    for (std::uint64_t k = 0; k < spec.steps; ++k) {
      compiled.evaluate(window.inputs(), action);
      const auto r = plant->step(*state, action, obs);
      out.push_back({e, k + 1, action, obs, r.reward});
      window.push(obs);
    }
  }
  return out;
}

std::vector<StepRecord> read_recorded_steps(const std::string& path, std::size_t n_obs, std::size_t n_action) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read recording '" + path + "'");
  std::string line;
  std::getline(in, line);  // header
  const std::size_t fixed = recording_columns({}, {}).size();
  std::vector<StepRecord> out;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.rfind("step,", 0) != 0) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    if (line.back() == ',') f.emplace_back();
    if (f.size() != fixed + n_obs + n_action) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) +
                               " fields, expected " + std::to_string(fixed + n_obs + n_action));
    }
    auto num = [&](std::size_t i) {
      char* end = nullptr;
      const double v = std::strtod(f[i].c_str(), &end);
      if (f[i].empty() || *end != '\0') {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": field " + std::to_string(i + 1) + " '" +
                                 f[i] + "' is not a number");
      }
      return v;
    };
    StepRecord s;
    s.episode = std::stoull(f[1]);
    s.step = std::stoull(f[2]);
    s.reward = num(8);
    for (std::size_t i = 0; i < n_obs; ++i) s.obs.push_back(num(fixed + i));
    for (std::size_t i = 0; i < n_action; ++i) s.action.push_back(num(fixed + n_obs + i));
    out.push_back(std::move(s));
  }
  return out;
}

Comparison compare_steps(const std::vector<StepRecord>& expected, const std::vector<StepRecord>& actual) {
  Comparison c;
  c.identical = expected.size() == actual.size();
  if (!c.identical) {
    c.first_difference = "step count: expected " + std::to_string(expected.size()) + ", recorded " +
                         std::to_string(actual.size());
  }
  const std::size_t n = std::min(expected.size(), actual.size());
  auto check = [&](double a, double b, std::size_t i, const std::string& what) {
    const double d = std::fabs(a - b);
    if (d > c.max_abs_diff || std::isnan(d)) c.max_abs_diff = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
    if (std::memcmp(&a, &b, sizeof a) != 0 && c.first_difference.empty()) {
      c.identical = false;
      std::ostringstream os;
      os.precision(17);
      os << "episode " << expected[i].episode << " step " << expected[i].step << " " << what << ": expected " << a
         << ", recorded " << b;
      c.first_difference = os.str();
    } else if (std::memcmp(&a, &b, sizeof a) != 0) {
      c.identical = false;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = expected[i];
    const auto& a = actual[i];
    if (e.episode != a.episode || e.step != a.step || e.obs.size() != a.obs.size() ||
        e.action.size() != a.action.size()) {
      c.identical = false;
      if (c.first_difference.empty()) c.first_difference = "row " + std::to_string(i) + ": episode/step/size differ";
      continue;
    }
    for (std::size_t j = 0; j < e.obs.size(); ++j) check(e.obs[j], a.obs[j], i, "obs[" + std::to_string(j) + "]");
    for (std::size_t j = 0; j < e.action.size(); ++j) check(e.action[j], a.action[j], i, "action[" + std::to_string(j) + "]");
    check(e.reward, a.reward, i, "reward");
    ++c.compared;
  }
  return c;
}

}  // namespace fuzzyrl::hil
