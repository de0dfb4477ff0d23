#include "rt_controller/controller/policy_intake.hpp"

#include <exception>

#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::controller {

std::variant<std::unique_ptr<ActivePolicy>, Rejection> PolicyIntake::admit(const policy::Policy& p,
                                                                           std::int64_t now_ns, Slot slot) {
  const auto reject = [&](std::string reason) { return Rejection{p.version, std::move(reason)}; };
  // Plant first: validating against the wrong spec would give a misleading reason.
  if (p.plant != spec_.name) {
    return reject("plant: policy is for '" + p.plant + "', this controller runs '" + spec_.name + "'");
  }
  if (p.version <= highest_) {
    return reject("version: " + std::to_string(p.version) + " is not newer than " + std::to_string(highest_));
  }
  if (slot == Slot::kShadow && p.version <= highest_shadow_) {
    return reject("version: shadow " + std::to_string(p.version) + " is not newer than shadow " +
                  std::to_string(highest_shadow_));
  }
  if (auto error = policy::validation_error(p, spec_)) return reject(*error);
  auto active = std::make_unique<ActivePolicy>();
  try {
    active->compiled = policy::CompiledPolicy::compile(p, spec_);
  } catch (const std::exception& e) {
    return reject(std::string("compile: ") + e.what());
  }
  const int lag = active->compiled.max_lag();
  if (lag < 0 || static_cast<std::size_t>(lag) >= window_depth_) {
    return reject("inputs: the policy reads lag " + std::to_string(lag) + ", the history window holds " +
                  std::to_string(window_depth_) + " steps (lags 0.." + std::to_string(window_depth_ - 1) + ")");
  }
  std::vector<unsigned char> bytes;
  active->compiled.append_bytes(bytes);
  if (slot == Slot::kActive && p.version == highest_shadow_ && bytes != shadow_bytes_) {
    return reject("promotion: version " + std::to_string(p.version) +
                  " ran in shadow with other rules; publish a new version");
  }
  active->version = p.version;
  active->offered_ns = now_ns;
  if (slot == Slot::kShadow) {
    highest_shadow_ = p.version;
    shadow_bytes_ = std::move(bytes);
  } else {
    highest_ = p.version;
  }
  return active;
}

}  // namespace fuzzyrl::controller
