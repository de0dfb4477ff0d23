#pragma once
// PolicyIntake: the non-real-time gate every incoming policy passes before the RT
// thread may see it: runtime validation, the right plant, inputs the history window
// can supply, a version newer than any accepted before; then compilation into the
// flat form. Rejections name the version and the reason.
//
// Versions: an active policy must be newer than every active one accepted before; a
// shadow candidate must be newer than every active one and every shadow before it,
// and does not raise the active floor, so that the same version can then be promoted
// by publishing it as active. A promotion (an active policy with the version of the
// last shadow) must carry exactly the rules that ran in shadow.
//
// Thread contract: one non-RT thread (the policy thread). Allocates and may take
// milliseconds (compilation); never called on the RT thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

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

  enum class Slot { kActive, kShadow };

  // A compiled policy ready to offer (to the active or the shadow slot), or the
  // rejection. See the version rules above.
  std::variant<std::unique_ptr<ActivePolicy>, Rejection> admit(const policy::Policy& policy, std::int64_t now_ns,
                                                              Slot slot = Slot::kActive);

  std::uint64_t highest_accepted() const { return highest_; }
  std::uint64_t highest_shadow() const { return highest_shadow_; }

 private:
  const policy::PlantSpec& spec_;
  std::size_t window_depth_;
  std::uint64_t highest_ = 0;
  std::uint64_t highest_shadow_ = 0;
  std::vector<unsigned char> shadow_bytes_;  // the last shadow's compiled form
};

}  // namespace fuzzyrl::controller
