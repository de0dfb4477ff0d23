// `fuzzyrl version`: what this build is.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

const Registrar kRegistrar{"version", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "Print the fuzzyrl version and build settings");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([json] {
    nlohmann::json j{{"name", "fuzzyrl"}, {"version", FUZZYRL_VERSION}, {"build_type", FUZZYRL_BUILD_TYPE}};
    if (*json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("fuzzyrl %s (%s)\n", FUZZYRL_VERSION, FUZZYRL_BUILD_TYPE);
    }
  });
}};

}  // namespace
}  // namespace fuzzyrl::cli
