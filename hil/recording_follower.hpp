#pragma once
// RecordingFollower: the episodes of a plant node's recording (hil/recorder.hpp) while
// the plant node is still writing it, for a process that watches a live run from
// outside (the demo's report). Each poll reads the complete lines added since the last
// one (a line being written is left for the next poll) and returns the episodes that
// ended in them, scored by plants/episode_figures.hpp like the plant node scores them.
//
// An episode ends when it has run `episode_steps` step rows; its policy version is the
// one of its last step, and it is "mixed" when its steps came from more than one
// version (a swap during it, or the controller's hold, version 0).
//
// Thread contract: one thread; allocates (not for a real-time loop).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plants/episode_figures.hpp"

namespace fuzzyrl::hil {

// The complete lines a growing file gained since the last call (a line still being
// written, without its newline, waits for the next call). A missing file has none.
class FileTail {
 public:
  explicit FileTail(std::filesystem::path path) : path_(std::move(path)) {}
  std::vector<std::string> lines();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::size_t offset_ = 0;  // bytes of complete lines read
};

struct RecordedEpisode {
  std::uint64_t index = 0;  // the recording's episode number
  plants::EpisodeFigures figures;
  std::uint64_t version = 0;
  bool mixed = false;
  double end_time = 0;  // plant time at its end: step rows so far times the control period
};

class RecordingFollower {
 public:
  RecordingFollower(std::filesystem::path path, std::uint64_t episode_steps, double control_period);
  // The episodes completed since the last call. A missing file is no episode yet.
  // Throws std::runtime_error when the header lacks a column it needs or a step row's
  // number is malformed, naming the file and line.
  std::vector<RecordedEpisode> poll();
  // Every episode completed so far, in order.
  const std::vector<RecordedEpisode>& all() const { return all_; }

 private:
  FileTail tail_;
  std::uint64_t episode_steps_;
  double period_;
  std::uint64_t lines_ = 0;  // complete lines read (for error messages)
  std::map<std::string, std::size_t> col_;
  std::uint64_t total_steps_ = 0;
  std::optional<RecordedEpisode> current_;
  std::vector<RecordedEpisode> all_;
};

}  // namespace fuzzyrl::hil
