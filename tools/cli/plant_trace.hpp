#pragma once
// The closed-loop trace of `fuzzyrl plant trace --policy`, shared with the commands
// that write the same CSV themselves (the demo's offline swing-up).
//
// Thread contract: plain function; allocates; any non-RT thread.
#include <cstdint>
#include <string>
#include <vector>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::cli {

// Steps the real plant `plant` ("cartpole", "ib", "mountaincar") for `steps` steps under `policy`
// as episode 0 of the harness's reference rollout with master seed `seed`
// (hil/rollout.hpp: the controller's observation window, so lagged inputs see the
// history), from the full state `init`, or when it is empty from the plant's reset
// with that episode's seed (hil/episodes.hpp). Returns CSV:
// the header "t,<observation names>,<action names>", then one row per step: the
// plant time at its end (step x the plant's control period, s), the observation
// reached and the action applied during it, each number in the shortest form that
// round-trips. Feeding the action columns to `plant trace --actions` from the same
// state reproduces the observations. Throws UserError naming the option (--plant,
// --init, --policy) for a bad plant, state or policy.
std::string policy_trace_csv(const std::string& plant, const std::vector<double>& init,
                             const policy::Policy& policy, std::uint64_t steps, std::uint64_t seed);

}  // namespace fuzzyrl::cli
