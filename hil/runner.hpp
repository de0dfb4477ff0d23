#pragma once
// The scenario runner behind `fuzzyrl hil run` (issue 8, "Scenarios").
//
// Starts the controller (fuzzyrl-controller next to this executable) and a plant node
// (`fuzzyrl plant run`, this executable) as separate processes on one DDS domain,
// publishes the scenario's policy on the transient-local policy topic, waits for each
// participant with a bound (and says which one did not show up), injects the process
// and policy faults on schedule, stops everything it started, and writes a run folder:
//
//   report.json      per-episode return/penalty/success, lateness and end-to-end
//                    percentiles, deadline misses, faults injected and the reactions
//                    seen (HOLD and recovery from the actions, rejections and policy
//                    restores from the status topic), accounting of every sample
//   recording.csv    every observation and action (hil/recorder.hpp); a restarted
//                    plant writes recording.2.csv
//   controller.toml, plant*.json, *.log, scenario.toml, and PNG plots
//
// Thread contract: run_scenario() on one thread; it owns its DDS participant and its
// children. Not real-time code.
#include <string>

#include <nlohmann/json.hpp>

#include "hil/scenario.hpp"

namespace fuzzyrl::hil {

struct RunOptions {
  std::string out_dir;  // created if missing
  int domain = 0;
  bool plots = true;
};

// Runs the scenario; returns the report (also written to out_dir/report.json). The
// report's "ok" is false with "error" saying what failed when a participant did not
// show up, the policy was rejected, or a process failed. Throws ScenarioError /
// std::invalid_argument for bad input (policy file, start states).
nlohmann::json run_scenario(const Scenario& scenario, const RunOptions& options);

// Reactions and accounting computed from a recording (exposed for tests):
// for each sample fault kind seen, the first HOLD action after the first faulted
// sample and the first non-HOLD action after the last one.
nlohmann::json analyse_recording(const std::string& path, double controller_period_s, int watchdog_periods);

}  // namespace fuzzyrl::hil
