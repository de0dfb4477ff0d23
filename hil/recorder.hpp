#pragma once
// The recording of a harness run: one CSV row per event, with a header naming every
// column, so numpy/pandas load it as it is and a test can account for every sample.
//
// kind:
//   reset  the plant's true observation at an episode start (obs columns)
//   step   one plant step: the action applied (action columns), the true observation
//          reached (obs columns) and its reward; events "stale_action" when no fresh
//          action had arrived (real time, zero-order hold)
//   obs    an observation written to the network (as sent: after NaN/stuck faults);
//          copy = 1 for a duplicate
//   drop   an observation the fault injector dropped (never sent)
//   act    an action received; seq = the observation it answers; e2e_us = arrival
//          minus that observation's stamp
// Numbers are written with 17 significant digits, so doubles round-trip exactly.
//
// Thread contract: one thread writes. Lines are flushed as written (line-buffered),
// so a killed process leaves a complete recording up to its last row.
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace fuzzyrl::hil {

struct RecordRow {
  const char* kind = "";
  std::uint64_t episode = 0;
  std::uint64_t step = 0;
  std::uint64_t seq = 0;
  double sim_time = 0.0;
  std::int64_t stamp_ns = 0;
  std::string events;
  int copy = 0;
  double reward = 0.0;
  std::uint64_t policy_version = 0;
  int hold = 0;
  double e2e_us = 0.0;
  double late_us = 0.0;
  std::span<const double> obs;     // empty: columns left blank
  std::span<const double> action;  // empty: columns left blank
};

class Recorder {
 public:
  // Throws std::runtime_error naming the path when it cannot be opened.
  Recorder(const std::string& path, const std::vector<std::string>& obs_names,
           const std::vector<std::string>& action_names);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void write(const RecordRow& row);
  std::uint64_t rows() const { return rows_; }

 private:
  std::FILE* file_ = nullptr;
  std::size_t n_obs_;
  std::size_t n_action_;
  std::uint64_t rows_ = 0;
};

// The column names of a recording, in order.
std::vector<std::string> recording_columns(const std::vector<std::string>& obs_names,
                                           const std::vector<std::string>& action_names);

}  // namespace fuzzyrl::hil
