#pragma once
// Deployment commands that talk to a running controller over DDS (cmd_controller.cpp):
// `fuzzyrl policy publish` (registered under `policy` by cmd_policy.cpp) and
// `fuzzyrl controller status`.
#include <CLI/CLI.hpp>

namespace fuzzyrl::cli {

void add_policy_publish(CLI::App& policy_command);

}  // namespace fuzzyrl::cli
