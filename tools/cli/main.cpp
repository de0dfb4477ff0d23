// fuzzyrl: the user-facing command line. Subcommands register themselves
// (command.hpp); this file only builds the app and maps errors to exit codes.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <utility>
#include <vector>

#include "tools/cli/command.hpp"
#include "trainer/distributed/cluster.hpp"
#include "trainer/distributed/distributed_engine.hpp"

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

namespace {

// Ranges every command shares. CLI11 reads "-1" into an unsigned option as 2^64 - 1
// (`--iterations -1` ran for ever, `--seed -1` became 18446744073709551615), so every
// unsigned option refuses a sign; `--threads` has an upper bound everywhere.
void guard_options(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    if (opt->get_type_name().rfind("UINT", 0) == 0) {
      opt->check(CLI::Validator(
          [](std::string& value) {
            const auto first = value.find_first_not_of(" \t");
            return first != std::string::npos && value[first] == '-'
                       ? std::string("must not be negative, got ") + value
                       : std::string();
          },
          "", ""));
    }
    if (opt->get_name() == "--threads") opt->check(CLI::Range(0, 1024));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) guard_options(*sub);
}

}  // namespace

}  // namespace fuzzyrl::cli

namespace {

// The command's outcome once this process's part of an MPI job (if any) is over:
// rank 0 stops the worker ranks before it returns.
int finish(int code) {
  fuzzyrl::trainer::distributed::Cluster::get().finish();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fuzzyrl::cli;
  namespace distributed = fuzzyrl::trainer::distributed;
  // Under mpirun / srun every rank but 0 only evaluates fitness for rank 0's search.
  try {
    distributed::Cluster& cluster = distributed::Cluster::start(&argc, &argv);
    if (!cluster.coordinator()) return distributed::serve(cluster);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzzyrl: error: %s\n", e.what());
    return 3;
  }
  CLI::App app{
      "fuzzyrl: learn interpretable fuzzy controllers from recorded plant data (FPSRL, FGPRL)\n"
      "and run them in a real-time controller over Fast DDS.",
      "fuzzyrl"};
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer(
      "Environment: FUZZYRL_DOMAIN (DDS domain id; default 90), FUZZYRL_DDS_PROFILE (Fast DDS profile file;\n"
      "default config/dds/localhost_only.xml), FUZZYRL_DDS_SECURITY (on by default; off turns DDS Security\n"
      "off), FUZZYRL_SECURITY_DIR (the CA and identities; default ~/.local/state/fuzzyrl/dds-security, made by\n"
      "tools/dds-security), FUZZYRL_RANK_TIMEOUT (under MPI: seconds rank 0 waits for a\n"
      "rank's answer before it ends the job; default 120).\n"
      "Under mpirun or srun, fpsrl, fgprl and trainer run spread their evaluations over the ranks (README,\n"
      "\"On a cluster\").");
  // Registration order depends on static initialisation; sort for a stable --help.
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, setup] : commands) setup(app);
  guard_options(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return finish(app.exit(e));
  } catch (const UserError& e) {
    const auto* sub = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    std::fprintf(stderr, "fuzzyrl%s%s: error: %s\n", sub ? " " : "", sub ? sub->get_name().c_str() : "", e.what());
    return finish(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzzyrl: error: %s\n", e.what());
    return finish(3);
  }
  return finish(exit_code());
}
