#include "hil/recording_follower.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace fuzzyrl::hil {
namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::size_t s = 0;
  for (;;) {
    const auto c = line.find(',', s);
    f.push_back(line.substr(s, c == std::string::npos ? std::string::npos : c - s));
    if (c == std::string::npos) break;
    s = c + 1;
  }
  return f;
}

}  // namespace

RecordingFollower::RecordingFollower(std::filesystem::path path, std::uint64_t episode_steps, double control_period)
    : tail_(std::move(path)), episode_steps_(episode_steps), period_(control_period) {}

std::vector<std::string> FileTail::lines() {
  std::vector<std::string> out;
  std::ifstream in(path_, std::ios::binary);
  if (!in) return out;
  in.seekg(static_cast<std::streamoff>(offset_));
  // (rdbuf, not istreambuf_iterator: GCC 12 warns falsely with -Wnull-dereference on the latter)
  std::ostringstream rest;
  rest << in.rdbuf();
  const std::string chunk = rest.str();
  std::size_t start = 0;
  for (;;) {
    const auto nl = chunk.find('\n', start);
    if (nl == std::string::npos) break;
    out.push_back(chunk.substr(start, nl - start));
    start = nl + 1;
  }
  offset_ += start;
  return out;
}

std::vector<RecordedEpisode> RecordingFollower::poll() {
  std::vector<RecordedEpisode> done;
  for (const auto& line : tail_.lines()) {
    ++lines_;
    const auto f = split_csv(line);
    if (col_.empty()) {
      for (std::size_t i = 0; i < f.size(); ++i) col_[f[i]] = i;
      for (const char* need : {"kind", "episode", "reward", "policy_version"}) {
        if (!col_.count(need)) {
          throw std::runtime_error(tail_.path().string() + ": the plant recording lacks column '" + need + "'");
        }
      }
      continue;
    }
    if (f.size() < col_.size() || f[col_["kind"]] != "step") continue;
    std::uint64_t ep = 0, version = 0;
    double reward = 0;
    try {
      ep = std::stoull(f[col_["episode"]]);
      reward = std::stod(f[col_["reward"]]);
      version = std::stoull(f[col_["policy_version"]]);
    } catch (const std::exception&) {
      throw std::runtime_error(tail_.path().string() + ":" + std::to_string(lines_) + ": a malformed step row");
    }
    ++total_steps_;
    if (!current_ || current_->index != ep) {
      current_ = RecordedEpisode{};
      current_->index = ep;
      current_->version = version;
    }
    RecordedEpisode& e = *current_;
    if (e.figures.steps > 0 && version != e.version) e.mixed = true;
    e.version = version;
    e.figures.add(reward);
    if (e.figures.steps == episode_steps_) {
      e.end_time = static_cast<double>(total_steps_) * period_;
      done.push_back(e);
      all_.push_back(e);
      current_.reset();
    }
  }
  return done;
}

}  // namespace fuzzyrl::hil
