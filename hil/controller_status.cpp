#include "hil/controller_status.hpp"

namespace fuzzyrl::hil {

const char* controller_state_name(msg::ControllerState state) {
  switch (state) {
    case msg::ControllerState::STARTING: return "STARTING";
    case msg::ControllerState::RUNNING: return "RUNNING";
    case msg::ControllerState::HOLD: return "HOLD";
  }
  return "?";
}

nlohmann::json controller_status_json(const msg::ControllerStatus& s) {
  nlohmann::json shadow = nullptr;
  if (s.shadow_version() != 0) {
    shadow = {{"version", s.shadow_version()},       {"cycles", s.shadow_cycles()},
              {"nonfinite", s.shadow_nonfinite()},   {"diff_mean", s.shadow_diff_mean()},
              {"diff_p99", s.shadow_diff_p99()},     {"diff_max", s.shadow_diff_max()},
              {"limit_share", s.shadow_limit_share()}, {"exec_p99_us", s.shadow_exec_p99_us()},
              {"exec_max_us", s.shadow_exec_max_us()}};
  }
  return {{"plant", s.plant()},
          {"state", controller_state_name(s.state())},
          {"active_version", s.active_version()},
          {"cycles", s.cycles()},
          {"deadline_misses", s.deadline_misses()},
          {"hold_entries", s.hold_entries()},
          {"stale_cycles", s.stale_cycles()},
          {"lateness_us", {{"p50", s.lateness_p50_us()}, {"p99", s.lateness_p99_us()}, {"max", s.lateness_max_us()}}},
          {"exec_us", {{"p50", s.exec_p50_us()}, {"p99", s.exec_p99_us()}, {"max", s.exec_max_us()}}},
          {"last_swap_version", s.last_swap_version()},
          {"rejections", s.rejections()},
          {"last_rejected_version", s.last_rejected_version()},
          {"last_rejection_reason", s.last_rejection_reason()},
          {"rejected_observations", s.rejected_observations()},
          {"invalid_observations", s.invalid_observations()},
          {"invalid_actions", s.invalid_actions()},
          {"actions_dropped", s.actions_dropped()},
          {"shadow_version", s.shadow_version()},
          {"shadow_cycles", s.shadow_cycles()},
          {"shadow_promotions", s.shadow_promotions()},
          {"shadow", shadow}};
}

}  // namespace fuzzyrl::hil
