#pragma once
// The options that say how a fitness is scored, shared by the commands that score
// given policies (`evaluate`, `compare`): the IB's data and start rows, T, gamma, the
// start states and threads. Each command adds its own --states, --real and --model.
#include <CLI/CLI.hpp>

#include "tools/cli/enum_option.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::cli {

inline void add_fitness_setup_options(CLI::App* cmd, trainer::FitnessSetup& setup) {
  cmd->add_option("--data", setup.data_path, "Data set CSV (IB start states)");
  add_enum_option(cmd, "--ib-starts", setup.ib_starts, trainer::parse_ib_starts, trainer::ib_starts_name,
                  "IB start rows: window (default, the paper's), reset (each trajectory's first row), mixed (half each) "
                  "or live (the benchmark's own reset at --ib-setpoint, where a live episode starts; no data set needed)");
  cmd->add_option("--ib-setpoint", setup.ib_setpoint, "IB live starts: the setpoint p (default 50, the live plant's)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--horizon", setup.horizon, "Steps T (default: cart-pole 500, IB 100)");
  cmd->add_option("--gamma", setup.gamma, "Discount (default: cart-pole 0.994, IB 0.97)");
  cmd->add_option("--n-states", setup.n_states, "Number of start states (default 100)");
  cmd->add_option("--seed", setup.seed, "Seed of the start states (and real IB noise) (default 1)");
  cmd->add_option("--threads", setup.threads, "Threads (0 = all cores)");
}

}  // namespace fuzzyrl::cli
