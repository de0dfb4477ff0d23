#pragma once
// PolicyIntake: the non-real-time gate every incoming policy passes before the RT
// thread may see it: runtime validation, the right plant, inputs the history window
// can supply, a version newer than any accepted before; then compilation into the
// flat form. Rejections name the version and the reason.
//
// Thread contract: one non-RT thread (the policy thread). Allocates and may take
// milliseconds (compilation); never called on the RT thread.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>

#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::controller {

struct Rejection {
  std::uint64_t version = 0;
  std::string reason;
};

class PolicyIntake {
 public:
  // `spec`: the controller's plant; `window_depth`: steps the history window holds.
  PolicyIntake(const policy::PlantSpec& spec, std::size_t window_depth)
      : spec_(spec), window_depth_(window_depth) {}

  // A compiled policy ready to offer, or the rejection. Accepting raises the
  // version floor, so a policy's version must exceed every accepted one.
  std::variant<std::unique_ptr<ActivePolicy>, Rejection> admit(const policy::Policy& policy, std::int64_t now_ns);

  std::uint64_t highest_accepted() const { return highest_; }

 private:
  const policy::PlantSpec& spec_;
  std::size_t window_depth_;
  std::uint64_t highest_ = 0;
};

}  // namespace fuzzyrl::controller
