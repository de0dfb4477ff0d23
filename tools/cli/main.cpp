// fuzzyrl: the user-facing command line. Subcommands register themselves
// (command.hpp); this file only builds the app and maps errors to exit codes.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <utility>
#include <vector>

#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

std::vector<std::pair<std::string, CommandSetup>>& registry() {
  static std::vector<std::pair<std::string, CommandSetup>> commands;
  return commands;
}

int& exit_code_storage() {
  static int code = 0;
  return code;
}

}  // namespace

Registrar::Registrar(const char* name, CommandSetup setup) { registry().emplace_back(name, std::move(setup)); }
void set_exit_code(int code) { exit_code_storage() = code; }

CLI::App* bench_group(CLI::App& app) {
  try {
    return app.get_subcommand("bench");
  } catch (const CLI::OptionNotFound&) {
    CLI::App* bench = app.add_subcommand("bench", "Benchmarks (each prints one JSON object with --json)");
    bench->require_subcommand(1);
    return bench;
  }
}
int exit_code() { return exit_code_storage(); }

}  // namespace fuzzyrl::cli

int main(int argc, char** argv) {
  using namespace fuzzyrl::cli;
  CLI::App app{
      "fuzzyrl: learn interpretable fuzzy controllers from recorded plant data (FPSRL, FGPRL)\n"
      "and run them in a real-time controller over Fast DDS.",
      "fuzzyrl"};
  app.require_subcommand(1);
  app.fallthrough(false);
  // Registration order depends on static initialisation; sort for a stable --help.
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, setup] : commands) setup(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const UserError& e) {
    const auto* sub = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    std::fprintf(stderr, "fuzzyrl%s%s: error: %s\n", sub ? " " : "", sub ? sub->get_name().c_str() : "", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzzyrl: error: %s\n", e.what());
    return 3;
  }
  return exit_code();
}
