#include "trainer/node/live_tracker.hpp"

#include <algorithm>

namespace fuzzyrl::trainer {

void LiveTracker::on_observation(std::uint64_t seq, std::uint64_t episode, double reward) {
  // A later episode closes every earlier one still open.
  while (!open_.empty() && open_.begin()->first < episode) {
    done_.push_back(open_.begin()->second);
    open_.erase(open_.begin());
  }
  Episode& e = open_[episode];
  e.figures.add(reward);
  seq_episode_[seq] = episode;
  while (!seq_episode_.empty() && seq_episode_.begin()->first + kSeqMemory < seq) seq_episode_.erase(seq_episode_.begin());
}

void LiveTracker::on_action(std::uint64_t obs_seq, std::uint64_t version) {
  const auto s = seq_episode_.find(obs_seq);
  if (s == seq_episode_.end()) return;
  const auto it = open_.find(s->second);
  if (it == open_.end()) return;  // answers to an episode already closed change nothing
  Episode& e = it->second;
  if (!e.has_version) {
    e.version = version;
    e.has_version = true;
  } else if (e.version != version) {
    e.mixed = true;
  }
}

std::map<std::uint64_t, LiveTracker::Stats> LiveTracker::stats() const {
  // The full length is the most common one among complete episodes (on a tie the
  // longer): shorter ones are the episode in progress when tracking began and episodes
  // cut short by a reset command; a single longer one (an observation seen twice) must
  // not exclude all the others, as taking the longest would.
  std::map<std::uint64_t, int> lengths;
  for (const Episode& e : done_) ++lengths[e.figures.steps];
  std::uint64_t full = 0;
  int most = 0;
  for (const auto& [length, count] : lengths) {
    if (count >= most) {
      full = length;
      most = count;
    }
  }
  std::map<std::uint64_t, Stats> out;
  std::map<std::uint64_t, double> sums;
  for (const Episode& e : done_) {
    if (e.mixed || !e.has_version || e.figures.steps != full) continue;
    Stats& s = out[e.version];
    ++s.episodes;
    sums[e.version] += e.figures.penalty();
    if (e.figures.held_goal(e.figures.steps)) {
      ++s.successes;
      ++s.success_streak;
    } else {
      s.success_streak = 0;
    }
  }
  for (auto& [version, s] : out) s.mean_penalty = sums[version] / s.episodes;
  return out;
}

}  // namespace fuzzyrl::trainer
