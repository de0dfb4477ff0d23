#pragma once
// Child seeds of the trainer's searches and trainings, derived by hashing (SplitMix64's
// finaliser over the master seed, a stream constant and an index), never by
// arithmetic: `seed * 1000 + round` gave seed 1 round 1000 the seed of seed 2 round 0.
//
// Thread contract: pure functions.
#include <cstdint>

namespace fuzzyrl::trainer {

inline std::uint64_t mix_seed(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// One constant per kind of child, so no two kinds share seeds either.
enum class SeedStream : std::uint64_t { kPsoRound = 1, kGpRound = 2, kIbNetwork = 3, kCartpoleNetwork = 4, kBenchPolicy = 5 };

// The seed of child `index` of `stream` under `master`.
inline std::uint64_t child_seed(std::uint64_t master, SeedStream stream, std::uint64_t index) {
  return mix_seed(mix_seed(mix_seed(master) ^ static_cast<std::uint64_t>(stream)) ^ index);
}

}  // namespace fuzzyrl::trainer
