#pragma once
// The controller's status sample as JSON, the same for the harness report
// (`controller.last_status`) and `fuzzyrl controller status --json`.
//
// Thread contract: pure functions; any non-RT thread (they allocate).
#include <nlohmann/json.hpp>

#include "idl/fuzzyrl.h"

namespace fuzzyrl::hil {

const char* controller_state_name(msg::ControllerState state);

// Every field of the sample; "shadow" is null when the shadow slot is empty, else the
// shadow's figures (version, cycles, nonfinite, diff_mean/p99/max, limit_share,
// exec_p99_us, exec_max_us).
nlohmann::json controller_status_json(const msg::ControllerStatus& status);

}  // namespace fuzzyrl::hil
