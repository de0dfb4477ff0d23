// Fuzz target: HIL scenario files (hil/scenario.hpp parse_scenario), the reader behind
// `fuzzyrl hil run`. A file is refused with a ScenarioError (no other exception type)
// or gives a scenario the runner can use as it is: a plain name (it names the run
// folder), finite start states within the plant's bounds, counts and the watchdog of
// at least 1, a policy path.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "hil/scenario.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hil::Scenario s;
  try {
    s = hil::parse_scenario(text, "fuzz.toml", "/base");
  } catch (const hil::ScenarioError&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_scenario threw another type than ScenarioError: ") + e.what());
  }
  if (s.name.empty() || s.name.find('/') != std::string::npos || s.name.rfind("..", 0) == 0) {
    fuzz::bug("accepted scenario name '" + s.name + "'");
  }
  if (s.plant.name != "cartpole" && s.plant.name != "ib") fuzz::bug("accepted plant '" + s.plant.name + "'");
  for (const auto& state : s.start_states) {
    for (const double v : state) {
      if (!std::isfinite(v) || std::abs(v) > 1e6) fuzz::bug("accepted start state value " + std::to_string(v));
    }
  }
  if (s.steps < 1 || s.episodes < 1) fuzz::bug("accepted steps or episodes below 1");
  if (s.watchdog_periods < 1) fuzz::bug("accepted controller.watchdog_periods " + std::to_string(s.watchdog_periods));
  if (!(s.controller_rate_hz > 0) || !std::isfinite(s.controller_rate_hz)) fuzz::bug("accepted controller.rate_hz");
  if (s.policy_path.empty()) fuzz::bug("accepted an empty policy path");
  return 0;
}
