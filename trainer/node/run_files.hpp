#pragma once
// RunFiles: a trainer run's folder, its human log (trainer.log, and the node's log
// callback) and its event stream (events.jsonl, one JSON object per line, which the
// demo follows while the run goes on).
//
// Thread contract: say() and event() may be called from any thread (one mutex);
// not real-time safe.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace fuzzyrl::trainer {

// The shortest text that reads back as the same double ("0.1", "1e+300").
std::string num(double v);
// The current UTC time as 2026-12-24T00:00:00Z.
std::string utc_now();

class RunFiles {
 public:
  using Log = std::function<void(const std::string&)>;
  // Creates dir and dir/policies. Throws std::runtime_error naming the folder.
  RunFiles(const std::string& dir, Log log);
  double elapsed() const;  // seconds since construction
  void say(const std::string& line);
  // An event: {"t": seconds since start, "event": name, ...fields}.
  void event(const std::string& name, nlohmann::json fields = nlohmann::json::object());
  std::filesystem::path path(const std::string& name) const { return std::filesystem::path(dir_) / name; }

 private:
  std::string dir_;
  Log log_;
  std::chrono::steady_clock::time_point t0_;
  std::mutex mutex_;
  std::ofstream text_, events_;
};

}  // namespace fuzzyrl::trainer
