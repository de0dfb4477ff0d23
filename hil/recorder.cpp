#include "hil/recorder.hpp"

#include <cinttypes>
#include <cstring>
#include <stdexcept>

namespace fuzzyrl::hil {

std::vector<std::string> recording_columns(const std::vector<std::string>& obs_names,
                                           const std::vector<std::string>& action_names) {
  std::vector<std::string> cols{"kind",   "episode", "step",           "seq",  "sim_time", "stamp_ns", "events",
                                "copy",   "reward",  "policy_version", "hold", "e2e_us",   "late_us"};
  for (const auto& n : obs_names) cols.push_back("obs_" + n);
  for (const auto& n : action_names) cols.push_back("act_" + n);
  return cols;
}

Recorder::Recorder(const std::string& path, const std::vector<std::string>& obs_names,
                   const std::vector<std::string>& action_names)
    : n_obs_(obs_names.size()), n_action_(action_names.size()) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write recording '" + path + "': " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOLBF, 1 << 16);
  const auto cols = recording_columns(obs_names, action_names);
  for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(file_, "%s%s", i ? "," : "", cols[i].c_str());
  std::fputc('\n', file_);
}

Recorder::~Recorder() {
  if (file_ != nullptr) std::fclose(file_);
}

void Recorder::write(const RecordRow& r) {
  std::fprintf(file_, "%s,%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%.17g,%" PRId64 ",%s,%d,%.17g,%" PRIu64 ",%d,%.6g,%.6g",
               r.kind, r.episode, r.step, r.seq, r.sim_time, r.stamp_ns, r.events.c_str(), r.copy, r.reward,
               r.policy_version, r.hold, r.e2e_us, r.late_us);
  for (std::size_t i = 0; i < n_obs_; ++i) {
    if (i < r.obs.size()) {
      std::fprintf(file_, ",%.17g", r.obs[i]);
    } else {
      std::fputc(',', file_);
    }
  }
  for (std::size_t i = 0; i < n_action_; ++i) {
    if (i < r.action.size()) {
      std::fprintf(file_, ",%.17g", r.action[i]);
    } else {
      std::fputc(',', file_);
    }
  }
  std::fputc('\n', file_);
  ++rows_;
}

}  // namespace fuzzyrl::hil
