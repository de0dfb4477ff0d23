#pragma once
// LiveTracker: the live penalty of each policy version, from the observation and
// action topics the trainer node listens to.
//
// An episode is the run of observations with one `episode` number. Its penalty is
// minus the sum of the observations' rewards (the reset observation carries 0), i.e.
// what the demo reports: cart-pole the steps outside the goal, IB the cost. The
// version of an episode is the policy_version of the actions answering its
// observations; an episode answered by two versions (a swap, or HOLD's version 0
// during it) is "mixed" and counts for none. An episode is complete when a later
// episode has started; only complete episodes of the full length (the most common
// length among complete episodes, the longer on a tie) count, so the episode in
// progress when the tracker started, episodes cut short by a reset command and an
// episode that saw an observation twice are left out.
//
// An episode "held the goal" by plants/episode_figures.hpp's rule (its trailing run of
// observations in the goal covers at least a quarter of it), the rule of the plant
// node and the demo's report too.
//
// Thread contract: not thread-safe; the node calls it under its LiveLink mutex.
// Allocates (maps); bounded: only the last kSeqMemory observation numbers are kept
// for attributing actions, and only the episodes still open.
#include <cstdint>
#include <map>
#include <vector>

#include "plants/episode_figures.hpp"

namespace fuzzyrl::trainer {

class LiveTracker {
 public:
  struct Stats {
    int episodes = 0;          // complete single-version full-length episodes
    double mean_penalty = 0.0;
    int successes = 0;         // of those, the episodes that held the goal at the end
    int success_streak = 0;    // the newest ones in a row that did
  };

  void on_observation(std::uint64_t seq, std::uint64_t episode, double reward);
  void on_action(std::uint64_t obs_seq, std::uint64_t version);

  // Per version, over the episodes that count (see above).
  std::map<std::uint64_t, Stats> stats() const;

 private:
  struct Episode {
    plants::EpisodeFigures figures;  // over the observations, the reset's (reward 0) included
    std::uint64_t version = 0;
    bool has_version = false;
    bool mixed = false;
  };
  static constexpr std::uint64_t kSeqMemory = 4096;
  std::map<std::uint64_t, Episode> open_;             // by episode number
  std::map<std::uint64_t, std::uint64_t> seq_episode_;  // recent observation seq -> episode
  std::vector<Episode> done_;
};

}  // namespace fuzzyrl::trainer
