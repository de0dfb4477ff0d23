// fuzzyrl-controller: the real-time fuzzy controller node (issue 7).
//
//   fuzzyrl-controller --config F [--policy P.json] [--domain N] [--seconds S] [--trigger time|observation]
//
// Runs until SIGINT/SIGTERM (or for S seconds), then stops its threads and deletes
// its DDS participant before exiting. Exit codes: 0 ok, 2 bad configuration or
// arguments, 3 runtime failure (e.g. DDS).
#include <csignal>
#include <cstdio>
#include <ctime>
#include <exception>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "idl/dds_participant.hpp"
#include "rt_controller/controller/config.hpp"
#include "rt_controller/controller/controller_node.hpp"
#include "rt_controller/policy/policy_json.hpp"

namespace {

using fuzzyrl::controller::ConfigError;
using fuzzyrl::controller::ControllerConfig;

void log_line(const std::string& line) { std::fprintf(stderr, "fuzzyrl-controller: %s\n", line.c_str()); }

// Waits for SIGINT/SIGTERM (blocked in every thread, so only this wait sees them) or
// until `seconds` (> 0) have passed.
int wait_for_stop(double seconds) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  timespec start{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  while (true) {
    timespec tick{0, 100'000'000};
    const int sig = sigtimedwait(&set, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) return sig;
    if (seconds > 0.0) {
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      const double elapsed = static_cast<double>(now.tv_sec - start.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec - start.tv_nsec);
      if (elapsed >= seconds) return 0;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fuzzyrl-controller: fixed-rate fuzzy controller over Fast DDS with policy hot swap",
               "fuzzyrl-controller"};
  std::string config_path, policy_path, transport, trigger;
  std::optional<int> domain, priority, cpu;
  std::optional<double> seconds, rate;
  app.add_option("--config", config_path, "TOML config file (config/controller/*.toml)")->required();
  app.add_option("--policy", policy_path, "initial policy file (JSON), overrides policy_file");
  app.add_option("--domain", domain, "DDS domain id (overrides FUZZYRL_DOMAIN and the file)");
  app.add_option("--seconds", seconds, "stop after this many seconds");
  app.add_option("--rate", rate, "cycle rate in Hz (overrides rate_hz)");
  app.add_option("--priority", priority, "SCHED_FIFO priority, 0 = normal scheduling");
  app.add_option("--cpu", cpu, "pin the real-time thread to this CPU, -1 = no pinning");
  app.add_option("--transport", transport, "default, shm or udp");
  app.add_option("--trigger", trigger, "time (a cycle per period) or observation (a cycle per arrival)");
  app.footer("Environment: FUZZYRL_DOMAIN (DDS domain id), FUZZYRL_DDS_PROFILE (Fast DDS profile file),\n"
             "FUZZYRL_DDS_SECURITY (on by default: the controller authenticates as role 'controller' and takes\n"
             "policies only from writers the signed permissions allow; off turns DDS Security off),\n"
             "FUZZYRL_SECURITY_DIR (the CA and identities, made by tools/dds-security).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  // Block the stop signals before any thread exists; wait_for_stop() takes them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  ControllerConfig config;
  std::optional<fuzzyrl::controller::ControllerNode> node;
  try {
    config = fuzzyrl::controller::load_config(config_path);
    config.domain = fuzzyrl::dds::domain_from_env(config.domain);
    if (domain) config.domain = *domain;
    if (seconds) config.seconds = *seconds;
    if (rate) config.rate_hz = *rate;
    if (priority) config.priority = *priority;
    if (cpu) config.cpu = *cpu;
    if (!transport.empty()) config.transport = transport;
    if (!trigger.empty()) config.trigger = fuzzyrl::controller::parse_trigger(trigger, "command line");
    if (!policy_path.empty()) config.policy_file = policy_path;
    fuzzyrl::controller::check_config(config, "command line");
    node.emplace(config, log_line);
    if (!config.policy_file.empty()) {
      fuzzyrl::policy::Policy initial;
      try {
        initial = fuzzyrl::policy::read_policy_file(config.policy_file);
      } catch (const std::exception& e) {
        // A missing or bad policy file is bad input like a bad config (exit 2).
        throw ConfigError(std::string("policy_file: ") + e.what());
      }
      node->set_initial_policy(initial);
      log_line("initial policy: " + config.policy_file + " (version " + std::to_string(initial.version) + ")");
    }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "fuzzyrl-controller: error: %s\n", e.what());
    return 2;
  } catch (const fuzzyrl::policy::ValidationError& e) {
    std::fprintf(stderr, "fuzzyrl-controller: error: policy: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzzyrl-controller: error: %s\n", e.what());
    return 3;
  }

  log_line("plant " + config.plant + ", " + std::to_string(config.rate_hz) + " Hz, domain " +
           std::to_string(config.domain) + ", transport " + config.transport + ", trigger " + fuzzyrl::controller::trigger_name(config.trigger) + ", watchdog " +
           std::to_string(config.watchdog_periods) + " periods");
  node->start();
  log_line("running");
  const int sig = wait_for_stop(config.seconds);
  log_line(sig != 0 ? std::string("stopping on ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") : "stopping (--seconds)");
  node->stop();
  const auto& k = node->core().counters();
  log_line("cycles " + std::to_string(k.cycles.load()) + ", deadline misses " + std::to_string(node->loop().misses()) +
           ", hold entries " + std::to_string(k.hold_entries.load()) + ", swaps " + std::to_string(k.swaps.load()) +
           ", policy rejections " + std::to_string(node->rejections()) + ", rejected observations " +
           std::to_string(node->rejected_observations()) + ", invalid observations " +
           std::to_string(k.invalid_observations.load()) + ", invalid policy outputs " +
           std::to_string(k.invalid_actions.load()) + ", actions dropped " + std::to_string(k.actions_dropped.load()));
  node.reset();  // participants deleted before exit
  return 0;
}
