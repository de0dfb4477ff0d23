#pragma once
// The paper's batch data sets (section 3): random-action trajectories of a plant,
// written as one CSV file that numpy and pandas load as it is.
//
// CSV layout, header first, no comment lines:
//   traj, step, <observation names>, <action names>, next_<observation names>, reward
//   [, full_<full_state_names()>]   (only for plants whose full state is more than the
//                                    observation, i.e. IB: the state BEFORE the step,
//                                    enough to restart the real plant from that row)
// cart-pole: theta,theta_dot,rho,rho_dot / force;  IB: v,g,h,p,c,f / delta_v,delta_g,delta_h.
// Numbers are written in the shortest form that round-trips (std::to_chars), so the
// same seed gives the same bytes, and reading a file back gives the exact doubles.
//
// Seeds: trajectory t draws its start state and its actions from seeds derived from
// (config.seed, t) only, so trajectories may be generated on any number of threads
// in any order and the file is the same.
//
// Thread contract: all functions are reentrant; generate_dataset() runs worker
// threads internally and calls `progress` on the calling thread only.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "plants/plant.hpp"

namespace fuzzyrl::plants {

struct DatasetConfig {
  std::string plant;          // a plant of the registry (plants/registry.hpp)
  int trajectories = 100;     // total number of trajectories
  int steps = 100;            // steps per trajectory
  std::uint64_t seed = 1;     // master seed
  // IB only: trajectory t runs at setpoints[(t / per_setpoint) % setpoints.size()];
  // empty = the plant's default setpoint. Must be empty for the cart-pole.
  std::vector<double> setpoints;
  int per_setpoint = 10;
  // Worker threads; 0 = one per hardware thread. Does not change the output.
  int threads = 0;
};

// The paper's protocol: cart-pole 100 x 100 steps, uniformly random force in
// [-30, 30], theta ~ U[-pi, pi], rest 0 (|D| = 10,000); IB setpoints 10, 20, ..., 100
// with 10 trajectories of 1,000 steps each under uniformly random actions in
// [-1, 1]^3 (|D| = 100,000). Throws std::invalid_argument for an unknown plant.
DatasetConfig paper_dataset_config(const std::string& plant);

// The CSV header (column names, in order) for `plant`.
std::vector<std::string> dataset_columns(const Plant& plant);

// Writes the data set as CSV to `csv`. `progress` (if set) gets the fraction done,
// ending with 1.0. Throws std::invalid_argument naming a bad config field, and
// std::runtime_error if the stream fails.
void generate_dataset(const DatasetConfig& config, std::ostream& csv,
                      const std::function<void(double fraction)>& progress = {});

struct Dataset {
  std::string plant;                 // identified from the column names
  std::vector<std::string> columns;  // in file order
  std::size_t rows = 0;
  std::vector<double> values;        // row-major, rows x columns.size()

  // Index of the column, or -1 if missing.
  int column(const std::string& name) const;
  double at(std::size_t row, int col) const { return values[row * columns.size() + static_cast<std::size_t>(col)]; }
};

// Loads a data set file. Throws std::runtime_error "PATH:LINE: reason" for a missing
// or duplicate column, a NaN/inf, a non-numeric or empty field, a ragged row, a
// non-integer traj/step, columns of no known plant, or no data rows.
Dataset read_dataset(const std::string& path);
// The same from a stream; `name` stands for the path in messages.
Dataset read_dataset(std::istream& in, const std::string& name);

}  // namespace fuzzyrl::plants
