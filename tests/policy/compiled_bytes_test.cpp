// CompiledPolicy::append_bytes / from_bytes: what another MPI rank receives evaluates
// exactly as the original, and bytes that are cut short or inconsistent are refused.
#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy.hpp"
#include "rt_controller/policy/random_policy.hpp"

namespace fuzzyrl::policy {
namespace {

std::vector<CompiledPolicy> sample_policies(const PlantSpec& spec) {
  std::vector<CompiledPolicy> out;
  RandomPolicyOptions options;
  if (spec.name == "ib") {
    options.inputs = {"v@0", "g@3", "h@29", "f@0", "c@7"};
    options.inputs_per_rule = 3;
  }
  for (std::uint64_t seed = 1; seed <= 5; ++seed) out.push_back(CompiledPolicy::compile(random_policy(spec, seed, options), spec));
  out.push_back(CompiledPolicy::compile(uniform_random_policy(spec.name, 42, 1), spec));
  return out;
}

TEST(CompiledPolicyBytes, WhatIsReadEvaluatesBitForBitAsTheOriginal) {
  for (const char* plant : {"cartpole", "ib"}) {
    const PlantSpec& spec = *find_plant_spec(plant);
    const std::vector<CompiledPolicy> originals = sample_policies(spec);
    std::vector<unsigned char> bytes;
    for (const CompiledPolicy& p : originals) p.append_bytes(bytes);

    const unsigned char* cursor = bytes.data();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (const CompiledPolicy& original : originals) {
      const CompiledPolicy copy = CompiledPolicy::from_bytes(&cursor, bytes.data() + bytes.size());
      EXPECT_EQ(copy.input_count(), original.input_count());
      EXPECT_EQ(copy.action_count(), original.action_count());
      EXPECT_EQ(copy.version(), original.version());
      EXPECT_EQ(copy.complexity(), original.complexity());
      EXPECT_EQ(copy.max_lag(), original.max_lag());
      EXPECT_EQ(copy.used_inputs(), original.used_inputs());
      EXPECT_EQ(copy.uniform_random(), original.uniform_random());
      const std::size_t n = 100;
      std::vector<double> states(n * spec.inputs.size());
      for (double& x : states) x = u(rng) * (spec.name == "ib" ? 30.0 : 1.0) + (spec.name == "ib" ? 50.0 : 0.0);
      std::vector<double> a(n * original.action_count()), b(a.size());
      original.evaluate_batch(states.data(), n, spec.inputs.size(), a.data());
      copy.evaluate_batch(states.data(), n, spec.inputs.size(), b.data());
      EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << plant;
    }
    EXPECT_EQ(cursor, bytes.data() + bytes.size()) << "every policy read, nothing left";
  }
}

TEST(CompiledPolicyBytes, CutOrInconsistentBytesAreRefused) {
  const PlantSpec& spec = *find_plant_spec("cartpole");
  const CompiledPolicy p = CompiledPolicy::compile(random_policy(spec, 3), spec);
  std::vector<unsigned char> bytes;
  p.append_bytes(bytes);
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    const unsigned char* cursor = bytes.data();
    EXPECT_THROW(CompiledPolicy::from_bytes(&cursor, bytes.data() + len), std::invalid_argument) << len;
  }
  // The magic word, then input_count (u64): an input count of 0 leaves every
  // dimension reading an input beyond the spec.
  std::vector<unsigned char> bad = bytes;
  std::memset(bad.data() + 4, 0, 8);
  const unsigned char* cursor = bad.data();
  EXPECT_THROW(CompiledPolicy::from_bytes(&cursor, bad.data() + bad.size()), std::invalid_argument);
  bad = bytes;
  bad[0] ^= 0xFF;
  cursor = bad.data();
  EXPECT_THROW(CompiledPolicy::from_bytes(&cursor, bad.data() + bad.size()), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::policy
