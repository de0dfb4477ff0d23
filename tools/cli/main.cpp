// fuzzyrl: the user-facing command line. Subcommands register themselves
// (command.hpp); this file only builds the app and maps errors to exit codes.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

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
    // --help shows every default: an option that takes a value and whose text does not
    // give its default shows the bound variable's initial value (CLI11's "=VALUE").
    const std::string& text = opt->get_description();
    if (opt->get_items_expected_min() > 0 && !opt->get_required() && opt->get_default_str().empty() &&
        text.find("default") == std::string::npos) {
      opt->capture_default_str();
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) guard_options(*sub);
}

// The whole command line: every registered subcommand, the shared option checks.
void build_app(CLI::App& app) {
  app.name("fuzzyrl");
  app.description(
      "fuzzyrl: learn interpretable fuzzy controllers from recorded plant data (FPSRL, FGPRL)\n"
      "and run them in a real-time controller over Fast DDS.");
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer(
      "Environment: FUZZYRL_DOMAIN (DDS domain id; default 90), FUZZYRL_DDS_PROFILE (Fast DDS profile file;\n"
      "default config/dds/localhost_only.xml), FUZZYRL_DDS_QOS (the endpoints' QoS profiles; default\n"
      "config/dds/qos_profiles.xml), FUZZYRL_DDS_SECURITY (on by default; off turns DDS Security\n"
      "off), FUZZYRL_SECURITY_DIR (the CA and identities; default ~/.local/state/fuzzyrl/dds-security, made by\n"
      "tools/dds-security), FUZZYRL_RANK_TIMEOUT (under MPI: seconds rank 0 waits for a\n"
      "rank's answer before it ends the job; default 120), FUZZYRL_RUNS (the runs root, where demo, trainer\n"
      "run, hil run and bench soak make their run folders by default and `runs list` looks; default runs/).\n"
      "Under mpirun or srun, fpsrl, fgprl, paper and trainer run spread their evaluations over the ranks (README,\n"
      "\"On a cluster\").\n"
      "Exit codes (every subcommand): 0 ok; 1 a check failed (an invalid policy, a replay mismatch, a rejected\n"
      "or failed deployment, a target not met); 2 a usage or input error (an option, a file, a value); 3 the\n"
      "work failed (DDS, a child process, the file system). With --json an error is also one JSON object on\n"
      "stdout: {\"error\", \"exit_code\", \"command\"}.");
  // Registration order depends on static initialisation; sort for a stable --help.
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, setup] : commands) setup(app);
  guard_options(app);
}

}  // namespace

int run_command(const std::vector<std::string>& args) {
  CLI::App app;
  build_app(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses a vector from the back
  const std::string command = args.empty() ? "fuzzyrl" : "fuzzyrl " + args.front();
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw UserError(command + ": " + e.what());
  }
  const int code = exit_code();
  set_exit_code(0);
  return code;
}

}  // namespace fuzzyrl::cli

namespace {

// The command's outcome once this process's part of an MPI job (if any) is over:
// rank 0 stops the worker ranks before it returns.
int finish(int code) {
  fuzzyrl::trainer::distributed::Cluster::get().finish();
  return code;
}

// The exit codes every subcommand shares (also in `fuzzyrl --help`).
constexpr int kExitUsage = 2;    // a usage or input error: an option, a file, a value
constexpr int kExitFailure = 3;  // the work failed: DDS, a child process, the file system

bool wants_json(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--json") return true;
  }
  return false;
}

// An error ends the command: the message on stderr and, with --json, also as the one
// JSON object on stdout, so that a script reading stdout sees it.
int fail(int code, const std::string& command, const std::string& message, bool json) {
  if (json) std::printf("%s\n", nlohmann::json{{"error", message}, {"exit_code", code}, {"command", command}}.dump().c_str());
  return finish(code);
}

std::string command_path(const CLI::App& app) {
  std::string path = "fuzzyrl";
  const CLI::App* at = &app;
  while (true) {
    const auto subs = at->get_subcommands();
    if (subs.empty()) break;
    at = subs.front();
    path += " " + at->get_name();
  }
  return path;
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
  CLI::App app;
  build_app(app);

  const bool json = wants_json(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and friends (CLI11's exit code 0) print and end normally; every other
    // parse error (CLI11 numbers them 101-127) is a usage error.
    const int cli11_code = app.exit(e);
    if (cli11_code == 0) return finish(0);
    return fail(kExitUsage, command_path(app), e.what(), json);
  } catch (const UserError& e) {
    const std::string command = command_path(app);
    std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    return fail(kExitUsage, command, e.what(), json);
  } catch (const std::exception& e) {
    const std::string command = command_path(app);
    std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    return fail(kExitFailure, command, e.what(), json);
  }
  return finish(exit_code());
}
