// Child seeds (trainer/seeds.hpp): the trainer node's rounds and the networks' trainings
// never share a seed across master seeds, as `seed * 1000 + round` did.
#include <cstdint>
#include <set>

#include <gtest/gtest.h>

#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {
namespace {

TEST(Seeds, NoCollisionAcrossMasterSeedsRoundsOrStreams) {
  // The old formula's collision: master 1 round 1000 against master 2 round 0.
  EXPECT_NE(child_seed(1, SeedStream::kPsoRound, 1000), child_seed(2, SeedStream::kPsoRound, 0));
  std::set<std::uint64_t> seen;
  std::size_t made = 0;
  for (std::uint64_t master = 0; master < 20; ++master) {
    for (const SeedStream s : {SeedStream::kPsoRound, SeedStream::kGpRound, SeedStream::kIbNetwork,
                               SeedStream::kCartpoleNetwork, SeedStream::kBenchPolicy}) {
      for (std::uint64_t i = 0; i < 2000; ++i) {
        seen.insert(child_seed(master, s, i));
        ++made;
      }
    }
  }
  EXPECT_EQ(seen.size(), made);
  // The same inputs, the same seed.
  EXPECT_EQ(child_seed(7, SeedStream::kGpRound, 3), child_seed(7, SeedStream::kGpRound, 3));
}

}  // namespace
}  // namespace fuzzyrl::trainer
