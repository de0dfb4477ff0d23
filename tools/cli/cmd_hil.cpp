// `fuzzyrl hil run SCENARIO_FILE [--json]`: runs a hardware-in-the-loop scenario
// (hil/runner.hpp) with the real controller and plant node processes and writes the
// run folder. The report carries two verdicts (hil/verdict.hpp): the harness's
// (the run completed, nothing lost, every fault handled as expected) and the
// control's (the episodes that reached the goal). Exit code 1 when the report's "ok"
// is false: the harness verdict failed, or --require-goal and the control verdict
// failed; the report and the text summary say which. Progress lines on stderr every
// --progress seconds (none in a shorter run; --quiet: none at all).
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "hil/runner.hpp"
#include "hil/verdict.hpp"
#include "idl/dds_participant.hpp"
#include "plants/registry.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/runs.hpp"

namespace fuzzyrl::cli {
namespace {

struct HilRunOptions {
  std::string scenario;
  std::string out;
  int domain = -1;
  bool no_plots = false;
  bool json = false;
  bool require_goal = false;
  bool quiet = false;
  double progress_s = 10.0;
};

// "hil: step S/T (P %), episode E/N, elapsed X s, left ~Y s" on stderr.
void print_progress(const hil::RunProgress& p) {
  const double percent = p.total_steps == 0 ? 0.0 : 100.0 * static_cast<double>(p.step) / static_cast<double>(p.total_steps);
  std::string left = p.left_s < 0 ? std::string("?") : "~" + std::to_string(std::llround(p.left_s));
  std::fprintf(stderr, "hil: step %llu/%llu (%.0f %%), episode %llu/%llu, elapsed %.0f s, left %s s\n",
               static_cast<unsigned long long>(p.step), static_cast<unsigned long long>(p.total_steps), percent,
               static_cast<unsigned long long>(p.episode + 1), static_cast<unsigned long long>(p.episodes),
               p.elapsed_s, left.c_str());
  std::fflush(stderr);
}

std::string default_out(const std::string& name) { return default_run_dir("hil", name).string(); }

void run(const HilRunOptions& o) {
  hil::Scenario scenario;
  try {
    scenario = hil::load_scenario(o.scenario);
  } catch (const hil::ScenarioError& e) {
    throw UserError(e.what());
  }
  hil::RunOptions options;
  options.out_dir = o.out.empty() ? default_out(scenario.name) : o.out;
  try {
    options.domain = o.domain >= 0 ? o.domain : dds::domain_from_env();
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  options.plots = !o.no_plots;
  if (o.require_goal && !plants::plant_info(scenario.plant.name).has_goal) {
    throw UserError("--require-goal: the " + scenario.plant.name + " plant has no goal");
  }
  options.require_goal = o.require_goal;
  if (!o.quiet) options.progress = print_progress;
  options.progress_every_s = o.progress_s;
  // The children die with us (PR_SET_PDEATHSIG); SIGPIPE from a closed pipe is ignored.
  std::signal(SIGPIPE, SIG_IGN);
  if (!o.quiet) {
    std::fprintf(stderr, "hil run: %s (%s, %s), domain %d, run folder %s\n", scenario.name.c_str(),
                 scenario.plant.name.c_str(), hil::mode_name(scenario.mode), options.domain, options.out_dir.c_str());
  }
  nlohmann::json report;
  try {
    report = hil::run_scenario(scenario, options);
  } catch (const hil::ScenarioError& e) {
    throw UserError(e.what());
  } catch (const std::invalid_argument& e) {
    throw UserError(e.what());
  }
  if (o.json) {
    std::printf("%s\n", report.dump().c_str());
  } else {
    std::fputs(hil::text_summary(report).c_str(), stdout);
  }
  if (!report.value("ok", false)) set_exit_code(1);
}

CLI::App* hil_group(CLI::App& app) {
  try {
    return app.get_subcommand("hil");
  } catch (const CLI::OptionNotFound&) {
    auto* group = app.add_subcommand("hil", "Hardware-in-the-loop scenarios");
    group->require_subcommand(1);
    return group;
  }
}

const Registrar kRegistrar{"hil~run", [](CLI::App& app) {
  auto* cmd = hil_group(app)->add_subcommand("run", "Run a scenario: plant node + controller processes over DDS");
  cmd->footer(
      "Two verdicts, in the report (\"harness\", \"control\") and the text summary: the harness's (the run\n"
      "completed, every episode ran all its steps, nothing lost, every injected fault handled as expected, a\n"
      "lockstep check identical) and the control's (the episodes that reached the plant's goal; the IB plant\n"
      "has none). Exit code 1 when the report's \"ok\" is false: the harness verdict failed (a participant\n"
      "that did not show up or a failed process included), or with --require-goal the control verdict\n"
      "failed; \"error\" and the summary say which. 2 a bad scenario or option; 3 the work failed otherwise\n"
      "(DDS, the file system).");
  auto o = std::make_shared<HilRunOptions>();
  cmd->add_option("scenario", o->scenario, "scenario file (TOML, see hil/scenarios/)")->required();
  cmd->add_option("--out", o->out, "run folder (default <runs root>/hil-<name>-<UTC stamp>; runs root: FUZZYRL_RUNS or runs/)");
  cmd->add_option("--domain", o->domain, "DDS domain (default: FUZZYRL_DOMAIN or 90)");
  cmd->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  cmd->add_flag("--json", o->json, "Print the report as one JSON object");
  cmd->add_flag("--require-goal", o->require_goal,
                "exit 1 also when an episode misses the goal (the control verdict; plants with a goal: cart-pole, mountain car)");
  cmd->add_option("--progress", o->progress_s, "seconds of wall time between progress lines on stderr (0: none)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_flag("--quiet", o->quiet, "no start and progress lines on stderr");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
