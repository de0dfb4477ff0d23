// Fuzz target: the controller's TOML configuration (rt_controller/controller/config.hpp
// parse_config), what fuzzyrl-controller --config and the HIL runner's [controller]
// table give it. A file is refused with a ConfigError (no other exception type) or
// gives a configuration check_config() accepts as it is.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "rt_controller/controller/config.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  controller::ControllerConfig c;
  try {
    c = controller::parse_config(text, "fuzz.toml");
  } catch (const controller::ConfigError&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_config threw another type than ConfigError: ") + e.what());
  }
  try {
    controller::check_config(c, "fuzz.toml");
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_config returned a configuration check_config refuses: ") + e.what());
  }
  return 0;
}
