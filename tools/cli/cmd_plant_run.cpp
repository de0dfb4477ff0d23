// `fuzzyrl plant run`: a plant node (hil/plant_node.hpp) as a process, the way the
// scenario runner, the demo and a user start one.
//
// The `plant` command group may also hold other subcommands (e.g. `plant trace` from
// plants/), so it is looked up before it is created. The registrar name sorts after
// any other "plant..." name so that a plain add_subcommand("plant") elsewhere runs first.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/plant_node.hpp"
#include "idl/dds_participant.hpp"
#include "plants/registry.hpp"
#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

struct PlantRunOptions {
  std::string plant = "cartpole";
  std::string mode = "lockstep";
  double period = 0.0;
  std::uint64_t seed = 1;
  std::vector<std::string> init;
  std::string start_from;
  std::uint64_t steps = 100;
  std::uint64_t episodes = 1;
  double duration = 0.0;
  int domain = -1;
  std::string record;
  double setpoint = 50.0;
  bool nonstationary = false;
  double discovery_timeout = 10.0;
  double action_timeout = 5.0;
  bool episodes_on_command = false;
  double command_timeout = 10.0;
  std::uint64_t require_policy = 0;
  // Faults (see hil/fault_injector.hpp); the scenario runner passes these through.
  double drop = 0, duplicate = 0, reorder = 0, nan = 0;
  double delay = 0, jitter = 0, reorder_delay = 0;
  std::string fault_window;  // FROM:UNTIL in steps, applies to every rated fault
  std::string drop_window, duplicate_window, reorder_window, nan_window;
  std::string stuck;         // FROM:UNTIL in steps
  std::uint64_t fault_seed = 1;
  bool json = false;
};

CLI::App* plant_group(CLI::App& app) {
  try {
    return app.get_subcommand("plant");
  } catch (const CLI::OptionNotFound&) {
    auto* group = app.add_subcommand("plant", "Plant commands");
    group->require_subcommand(1);
    return group;
  }
}

// "FROM:UNTIL" (either may be empty) -> window bounds.
void parse_window(const std::string& text, const char* option, hil::FaultWindow& w) {
  if (text.empty()) return;
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw UserError(std::string(option) + " must be FROM:UNTIL (steps), got '" + text + "'");
  try {
    if (colon > 0) w.from_step = std::stoull(text.substr(0, colon));
    if (colon + 1 < text.size()) w.until_step = std::stoull(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw UserError(std::string(option) + " must be FROM:UNTIL with step numbers, got '" + text + "'");
  }
}

hil::PlantNodeConfig to_config(const PlantRunOptions& o) {
  hil::PlantNodeConfig c;
  c.plant.name = o.plant;
  c.plant.ib_setpoint = o.setpoint;
  c.plant.ib_stationary = !o.nonstationary;
  c.mode = hil::parse_mode(o.mode);
  c.period_s = o.period;
  c.seed = o.seed;
  c.steps = o.steps;
  c.episodes = o.episodes;
  c.duration_s = o.duration;
  c.domain = o.domain >= 0 ? o.domain : dds::domain_from_env();
  c.record_path = o.record;
  c.discovery_timeout_s = o.discovery_timeout;
  c.action_timeout_s = o.action_timeout;
  c.episodes_on_command = o.episodes_on_command;
  c.command_timeout_s = o.command_timeout;
  c.require_policy_version = o.require_policy;
  auto plant = hil::make_hil_plant(c.plant);
  for (const auto& s : o.init) c.start_states.push_back(hil::parse_state(s));
  if (!o.start_from.empty()) {
    // FILE.csv:ROW (0-based data row).
    const auto colon = o.start_from.rfind(':');
    if (colon == std::string::npos) throw UserError("--start-from must be DATASET.csv:ROW, got '" + o.start_from + "'");
    std::size_t row = 0;
    try {
      row = std::stoull(o.start_from.substr(colon + 1));
    } catch (const std::exception&) {
      throw UserError("--start-from: row '" + o.start_from.substr(colon + 1) + "' is not a row number");
    }
    c.start_states.push_back(hil::state_from_dataset(*plant, o.start_from.substr(0, colon), row));
  }
  auto& f = c.faults;
  f.drop.rate = o.drop;
  f.duplicate.rate = o.duplicate;
  f.reorder.rate = o.reorder;
  f.nan.rate = o.nan;
  for (auto* w : {&f.drop, &f.duplicate, &f.reorder, &f.nan}) parse_window(o.fault_window, "--fault-window", *w);
  parse_window(o.drop_window, "--drop-window", f.drop);
  parse_window(o.duplicate_window, "--duplicate-window", f.duplicate);
  parse_window(o.reorder_window, "--reorder-window", f.reorder);
  parse_window(o.nan_window, "--nan-window", f.nan);
  if (!o.stuck.empty()) {
    f.stuck_enabled = true;
    parse_window(o.stuck, "--stuck", f.stuck);
  }
  f.delay_s = o.delay;
  f.jitter_s = o.jitter;
  f.reorder_delay_s = o.reorder_delay;
  f.seed = o.fault_seed;
  return c;
}

void on_signal(int) { hil::request_plant_node_stop(); }

void run(const PlantRunOptions& o) {
  hil::PlantNodeConfig config;
  try {
    config = to_config(o);
  } catch (const std::invalid_argument& e) {
    throw UserError(e.what());
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  // SIGTERM/SIGINT end the run cleanly: DDS entities deleted, summary printed.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::fprintf(stderr, "plant node: %s, %s, domain %d, %llu episode(s) of %llu steps\n", o.plant.c_str(),
               o.mode.c_str(), config.domain, static_cast<unsigned long long>(config.episodes),
               static_cast<unsigned long long>(config.steps));
  hil::PlantNodeSummary summary;
  try {
    summary = hil::run_plant_node(config);
  } catch (const std::invalid_argument& e) {
    throw UserError(e.what());
  }
  const auto j = summary.to_json();
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("stop: %s %s\nsteps %llu, stale %llu, resends %llu, dropped %llu\n", summary.stop_reason.c_str(),
                summary.message.c_str(), static_cast<unsigned long long>(summary.steps),
                static_cast<unsigned long long>(summary.stale_steps), static_cast<unsigned long long>(summary.resends),
                static_cast<unsigned long long>(summary.faults.dropped));
    for (const auto& e : summary.episodes) {
      std::printf("episode %llu: %llu steps, return %.6g, success %s\n", static_cast<unsigned long long>(e.episode),
                  static_cast<unsigned long long>(e.steps), e.ret, e.success ? "yes" : "no");
    }
  }
  if (summary.stop_reason != "done" && summary.stop_reason != "duration" && summary.stop_reason != "stopped") {
    std::fprintf(stderr, "plant node: %s: %s\n", summary.stop_reason.c_str(), summary.message.c_str());
    set_exit_code(1);
  }
}

const Registrar kRegistrar{"plant~run", [](CLI::App& app) {
  auto* cmd = plant_group(app)->add_subcommand("run", "Run a plant as a DDS node (lockstep or real time), with faults");
  auto o = std::make_shared<PlantRunOptions>();
  cmd->add_option("--plant", o->plant, plants::known_plant_names(" or "))->check(CLI::IsMember(plants::plant_names()));
  cmd->add_option("--mode", o->mode, "lockstep or realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  cmd->add_option("--period", o->period, "real time: step period in s (default: the plant's control period)");
  cmd->add_option("--seed", o->seed, "master seed; episode seeds derive from it");
  auto* init = cmd->add_option("--init", o->init, "start state, comma-separated full plant state (repeat: one per episode)");
  auto* from = cmd->add_option("--start-from", o->start_from, "start from a data set row: DATASET.csv:ROW");
  init->excludes(from);
  cmd->add_option("--steps", o->steps, "steps per episode");
  cmd->add_option("--episodes", o->episodes, "episodes");
  cmd->add_option("--duration", o->duration, "stop after S seconds of wall time (0: no limit)");
  cmd->add_option("--domain", o->domain, "DDS domain (default: FUZZYRL_DOMAIN or 90)");
  cmd->add_option("--record", o->record, "write the recording CSV here");
  cmd->add_option("--setpoint", o->setpoint, "IB setpoint p");
  cmd->add_flag("--nonstationary", o->nonstationary, "IB: drifting setpoint");
  cmd->add_option("--discovery-timeout", o->discovery_timeout, "s to wait for the controller to appear");
  cmd->add_option("--action-timeout", o->action_timeout, "lockstep: s to wait for one answer");
  cmd->add_flag("--episodes-on-command", o->episodes_on_command,
                "start every episode on a reset command (its state and seed) instead of by itself");
  cmd->add_option("--command-timeout", o->command_timeout, "with --episodes-on-command: s to wait for each reset");
  cmd->add_option("--require-policy", o->require_policy, "wait until the controller reports this policy version active (default 0: do not wait)");
  cmd->add_option("--drop", o->drop, "fault: probability to drop an observation");
  cmd->add_option("--duplicate", o->duplicate, "fault: probability to send an observation twice");
  cmd->add_option("--reorder", o->reorder, "fault: probability to hold an observation back by --reorder-delay");
  cmd->add_option("--reorder-delay", o->reorder_delay, "fault: s a reordered observation is held back");
  cmd->add_option("--nan", o->nan, "fault: probability to send NaN readings");
  cmd->add_option("--delay", o->delay, "fault: s added to every observation");
  cmd->add_option("--jitter", o->jitter, "fault: uniform extra delay up to S seconds");
  cmd->add_option("--fault-window", o->fault_window, "FROM:UNTIL steps (within an episode) where the rated faults act");
  cmd->add_option("--drop-window", o->drop_window, "FROM:UNTIL steps where --drop acts");
  cmd->add_option("--duplicate-window", o->duplicate_window, "FROM:UNTIL steps where --duplicate acts");
  cmd->add_option("--reorder-window", o->reorder_window, "FROM:UNTIL steps where --reorder acts");
  cmd->add_option("--nan-window", o->nan_window, "FROM:UNTIL steps where --nan acts");
  cmd->add_option("--stuck", o->stuck, "fault: FROM:UNTIL steps where the sensor repeats its last value");
  cmd->add_option("--fault-seed", o->fault_seed, "seed of the fault injector");
  cmd->add_flag("--json", o->json, "Print one JSON object (the run summary)");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
