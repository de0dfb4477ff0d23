#pragma once
// Child seeds of the trainer's searches and trainings, derived by hashing (SplitMix64's
// finaliser over the master seed, a stream constant and an index), never by
// arithmetic: `seed * 1000 + round` gave seed 1 round 1000 the seed of seed 2 round 0.
//
// Thread contract: pure functions.
#include <cstdint>

#include "plants/random.hpp"

namespace fuzzyrl::trainer {

inline std::uint64_t mix_seed(std::uint64_t z) { return plants::splitmix64(z); }

// One constant per kind of child, so no two kinds share seeds either.
enum class SeedStream : std::uint64_t { kPsoRound = 1, kGpRound = 2, kIbNetwork = 3, kCartpoleNetwork = 4, kBenchPolicy = 5 };

// The seed of child `index` of `stream` under `master`.
inline std::uint64_t child_seed(std::uint64_t master, SeedStream stream, std::uint64_t index) {
  return mix_seed(mix_seed(mix_seed(master) ^ static_cast<std::uint64_t>(stream)) ^ index);
}

}  // namespace fuzzyrl::trainer
