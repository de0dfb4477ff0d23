// RecordingFollower: the episodes of a recording the plant node is still writing, as
// the demo's report sees them, scored by the plant node's rules.
#include "hil/recording_follower.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hil/recorder.hpp"

namespace fuzzyrl::hil {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "hil_follow_" + std::to_string(getpid()) + "_" + name;
}

void step(Recorder& r, std::uint64_t episode, std::uint64_t k, double reward, std::uint64_t version,
          const std::vector<double>& obs) {
  RecordRow row;
  row.kind = "step";
  row.episode = episode;
  row.step = k;
  row.reward = reward;
  row.policy_version = version;
  row.obs = obs;
  r.write(row);
}

TEST(HilRecordingFollower, ScoresEpisodesAsTheyCompleteWhileTheFileGrows) {
  const std::string path = temp_path("grow.csv");
  RecordingFollower follow(path, 8, 0.02);
  EXPECT_TRUE(follow.poll().empty());  // no file yet
  const std::vector<double> obs{0, 0, 0, 0};
  {
    Recorder r(path, {"a", "b", "c", "d"}, {"force"});
    RecordRow reset;
    reset.kind = "reset";
    r.write(reset);
    // Episode 0 under version 1: outside the goal for 5 steps, then inside for 3.
    for (int k = 0; k < 8; ++k) step(r, 0, k + 1, k < 5 ? -1.0 : 0.0, 1, obs);
    // Episode 1: half of it under version 1, then version 2 (a swap): mixed.
    for (int k = 0; k < 4; ++k) step(r, 1, k + 1, -1.0, 1, obs);
    auto done = follow.poll();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_EQ(done[0].index, 0u);
    EXPECT_EQ(done[0].version, 1u);
    EXPECT_FALSE(done[0].mixed);
    EXPECT_EQ(done[0].figures.steps, 8u);
    EXPECT_DOUBLE_EQ(done[0].figures.penalty(), 5.0);
    EXPECT_EQ(done[0].figures.penalty_steps, 5u);
    EXPECT_EQ(done[0].figures.trailing_goal, 3u);
    EXPECT_TRUE(done[0].figures.held_goal(8));  // 3 of 8 at the end >= a quarter
    EXPECT_NEAR(done[0].end_time, 8 * 0.02, 1e-12);
    for (int k = 4; k < 8; ++k) step(r, 1, k + 1, 0.0, 2, obs);
  }
  // A line still being written (no newline yet) waits for the next poll.
  {
    std::ofstream out(path, std::ios::app);
    out << "step,2,1";
  }
  auto done = follow.poll();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].index, 1u);
  EXPECT_TRUE(done[0].mixed);
  EXPECT_EQ(done[0].version, 2u);
  EXPECT_TRUE(done[0].figures.held_goal(8));
  EXPECT_EQ(follow.all().size(), 2u);
  EXPECT_TRUE(follow.poll().empty());
  std::remove(path.c_str());
}

TEST(HilRecordingFollower, AFileThatIsNotAPlantRecordingIsNamed) {
  const std::string path = temp_path("other.csv");
  {
    std::ofstream out(path);
    out << "kind,episode,step\nstep,0,1\n";
  }
  RecordingFollower follow(path, 8, 0.02);
  try {
    follow.poll();
    FAIL() << "a recording without reward and policy_version was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("lacks column 'reward'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(EpisodeFigures, TheSwingUpRuleIsTheLastQuarterInTheGoal) {
  plants::EpisodeFigures f;
  for (int k = 0; k < 300; ++k) f.add(k < 225 ? -1.0 : 0.0);
  EXPECT_EQ(f.penalty_steps, 225u);
  EXPECT_TRUE(f.held_goal(300));
  f.add(-1.0);
  EXPECT_FALSE(f.held_goal(301));
  EXPECT_EQ(f.trailing_goal, 0u);
}

}  // namespace
}  // namespace fuzzyrl::hil
