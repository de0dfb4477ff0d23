#pragma once
// SplitMix64, the one seed mixer of the project (Steele, Lea and Flood 2014, the
// generator Java's SplittableRandom uses): every layer above plants/ derives its seeds
// and one-off draws from these two functions, so there is one copy to get right and
// a seed means the same thing everywhere. The search's streams (xoshiro256**,
// trainer/optimizer/random_stream.hpp) and the IB's own generator seed through it; the
// IB's reference generator (plants/ib/ib_random.hpp) is the Python reference's, not this.
//
// Header-only, pure functions, any thread.
#include <cstdint>

namespace fuzzyrl::plants {

inline constexpr std::uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ULL;  // 2^64 / golden ratio

// SplitMix64's output function: a bijection of 64-bit words that mixes every input bit
// into every output bit.
constexpr std::uint64_t splitmix64_finalize(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// One SplitMix64 step from state `z`: the generator's next output (the state advanced
// by the gamma, then finalised). Used as a hash of a seed.
constexpr std::uint64_t splitmix64(std::uint64_t z) { return splitmix64_finalize(z + kSplitMixGamma); }

// The k-th output (k = 0, 1, ...) of the SplitMix64 stream started at `master`, without
// stepping through the ones before: independent seeds for items that any thread may
// make in any order (data-set trajectories, harness episodes).
constexpr std::uint64_t splitmix64_nth(std::uint64_t master, std::uint64_t k) {
  return splitmix64_finalize(master + (k + 1) * kSplitMixGamma);
}

// The stream itself, for a run of draws.
class SplitMix64Stream {
 public:
  explicit constexpr SplitMix64Stream(std::uint64_t seed) : state_(seed) {}
  constexpr std::uint64_t next() {
    state_ += kSplitMixGamma;
    return splitmix64_finalize(state_);
  }

 private:
  std::uint64_t state_;
};

// A uniform double in [0, 1) from the top 53 bits of a 64-bit word.
constexpr double unit_from_bits(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace fuzzyrl::plants
