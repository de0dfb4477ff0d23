// LiveTracker: live penalty per policy version from observation and action samples.
#include <gtest/gtest.h>

#include "trainer/node/live_tracker.hpp"

namespace fuzzyrl::trainer {
namespace {

// One episode of `steps` observations (the reset's first, reward 0), each answered by
// `version` (or by `second` from observation `switch_at` on); reward -1 at the first
// `outside` steps after the reset, 0 after.
void feed(LiveTracker& t, std::uint64_t& seq, std::uint64_t episode, int steps, int outside, std::uint64_t version,
          std::uint64_t second = 0, int switch_at = -1) {
  for (int k = 0; k < steps; ++k) {
    const double reward = (k > 0 && k <= outside) ? -1.0 : 0.0;
    t.on_observation(seq, episode, reward);
    t.on_action(seq, (switch_at >= 0 && k >= switch_at) ? second : version);
    ++seq;
  }
}

TEST(TrainerLiveTracker, CountsCompleteSingleVersionFullLengthEpisodes) {
  LiveTracker t;
  std::uint64_t seq = 100;
  feed(t, seq, 3, 40, 40, 2);       // in progress when tracking began: shorter, left out
  feed(t, seq, 4, 101, 80, 2);      // v2: 80
  feed(t, seq, 5, 101, 60, 2);      // v2: 60
  feed(t, seq, 6, 101, 10, 2, 3, 50);  // swapped during it: counts for none
  feed(t, seq, 7, 101, 20, 3);      // v3: 20
  feed(t, seq, 8, 30, 30, 3);       // cut short by a reset: left out
  feed(t, seq, 9, 101, 40, 3);      // v3: 40
  feed(t, seq, 10, 101, 0, 3);      // still open: not complete yet
  const auto s = t.stats();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.at(2).episodes, 2);
  EXPECT_DOUBLE_EQ(s.at(2).mean_penalty, 70.0);
  EXPECT_EQ(s.at(3).episodes, 2);
  EXPECT_DOUBLE_EQ(s.at(3).mean_penalty, 30.0);
  // The next episode's first observation completes episode 10.
  t.on_observation(seq++, 11, 0.0);
  EXPECT_EQ(t.stats().at(3).episodes, 3);
  EXPECT_DOUBLE_EQ(t.stats().at(3).mean_penalty, 20.0);
}

TEST(TrainerLiveTracker, AnEpisodeHoldsTheGoalWhenItsLastQuarterIsInIt) {
  LiveTracker t;
  std::uint64_t seq = 0;
  // 101 observations each: held when the trailing reward-0 run is >= 26 (a quarter).
  feed(t, seq, 1, 101, 90, 5);   // 10 in the goal at the end: not held
  feed(t, seq, 2, 101, 75, 5);   // 25 (+ nothing): 25 * 4 < 101, not held
  feed(t, seq, 3, 101, 74, 5);   // 26: held
  feed(t, seq, 4, 101, 0, 5);    // all but the reset in the goal: held
  feed(t, seq, 5, 101, 40, 6);   // another version's: its own streak
  t.on_observation(seq++, 6, 0.0);
  auto s = t.stats();
  EXPECT_EQ(s.at(5).episodes, 4);
  EXPECT_EQ(s.at(5).successes, 2);
  EXPECT_EQ(s.at(5).success_streak, 2);
  EXPECT_EQ(s.at(6).successes, 1);
  EXPECT_EQ(s.at(6).success_streak, 1);
  // An episode that falls at the end (in the goal first, outside from step 80 on)
  // breaks the streak.
  for (int k = 0; k < 101; ++k) {
    t.on_observation(seq, 7, k >= 80 ? -1.0 : 0.0);
    t.on_action(seq++, 5);
  }
  t.on_observation(seq++, 8, 0.0);
  s = t.stats();
  EXPECT_EQ(s.at(5).episodes, 5);
  EXPECT_EQ(s.at(5).successes, 2);
  EXPECT_EQ(s.at(5).success_streak, 0);
  EXPECT_TRUE(plants::held_goal_at_end(75, 300));
  EXPECT_FALSE(plants::held_goal_at_end(74, 300));
  EXPECT_FALSE(plants::held_goal_at_end(0, 0));
}

TEST(TrainerLiveTracker, OneLongerEpisodeDoesNotExcludeTheOthers) {
  LiveTracker t;
  std::uint64_t seq = 0;
  feed(t, seq, 1, 101, 50, 2);
  feed(t, seq, 2, 102, 50, 2);  // an observation seen twice: left out itself
  feed(t, seq, 3, 101, 30, 2);
  feed(t, seq, 4, 101, 0, 2);   // still open
  const auto s = t.stats();
  ASSERT_EQ(s.count(2), 1u);
  EXPECT_EQ(s.at(2).episodes, 2);
  EXPECT_DOUBLE_EQ(s.at(2).mean_penalty, 40.0);
}

TEST(TrainerLiveTracker, UnansweredEpisodesAndLateActionsCountForNone) {
  LiveTracker t;
  std::uint64_t seq = 0;
  for (int k = 0; k < 10; ++k) t.on_observation(seq++, 1, -1.0);  // no action at all
  feed(t, seq, 2, 10, 5, 4);
  t.on_observation(seq++, 3, 0.0);
  t.on_action(seq - 2, 9);  // answers the closed episode 2's last observation: ignored
  t.on_action(123456, 9);   // an observation never seen: ignored
  const auto s = t.stats();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s.at(4).episodes, 1);
  EXPECT_DOUBLE_EQ(s.at(4).mean_penalty, 5.0);
}

}  // namespace
}  // namespace fuzzyrl::trainer
