#pragma once
// Shared helpers of the controller tests.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/random_policy.hpp"

namespace fuzzyrl::controller::test {

inline policy::Policy random_cartpole(std::uint64_t seed, std::uint64_t version) {
  policy::RandomPolicyOptions o;
  o.version = version;
  return policy::random_policy(policy::cartpole_spec(), seed, o);
}

inline std::unique_ptr<ActivePolicy> make_active(const policy::Policy& p) {
  auto a = std::make_unique<ActivePolicy>();
  a->compiled = policy::CompiledPolicy::compile(p, *policy::find_plant_spec(p.plant));
  a->version = p.version;
  return a;
}

// Deterministic cart-pole-like observation values of sequence number `seq`.
inline ObservationSample cartpole_obs(std::uint64_t seq, std::uint64_t episode = 0) {
  ObservationSample s;
  s.seq = seq;
  s.episode = episode;
  s.stamp_ns = static_cast<std::int64_t>(seq) * 1000;
  s.n_values = 4;
  s.valid = true;
  const double t = static_cast<double>(seq);
  s.values = {std::sin(0.01 * t), 0.5 * std::cos(0.013 * t), 0.3 * std::sin(0.007 * t), 0.2 * std::cos(0.02 * t), 0,
              0, 0, 0};
  return s;
}

inline CoreOptions cartpole_options(std::int64_t period_ns = 1'000'000) {
  CoreOptions o;
  o.spec = &policy::cartpole_spec();
  o.observation_values = 4;
  o.period_ns = period_ns;
  o.watchdog_periods = 5;
  return o;
}

// Every action the core has pushed since the last drain.
inline std::vector<ActionSample> drain(ControllerCore& core) {
  std::vector<ActionSample> out;
  ActionSample a;
  while (core.pop_action(a)) out.push_back(a);
  return out;
}

// What `compiled` computes for the cart-pole observation `seq`.
inline std::vector<double> expected_cartpole_action(const policy::CompiledPolicy& compiled, std::uint64_t seq) {
  const ObservationSample s = cartpole_obs(seq);
  std::vector<double> out(compiled.action_count());
  compiled.evaluate(std::span<const double>(s.values.data(), 4), out);
  return out;
}

}  // namespace fuzzyrl::controller::test
