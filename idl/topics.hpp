#pragma once
// The one place that names the DDS topics of fuzzyrl (DESIGN.md, "DDS contract").
#include <string>

namespace fuzzyrl::dds {

inline std::string observation_topic(const std::string& plant) { return "fuzzyrl/" + plant + "/observation"; }
inline std::string action_topic(const std::string& plant) { return "fuzzyrl/" + plant + "/action"; }
inline std::string plant_command_topic(const std::string& plant) { return "fuzzyrl/" + plant + "/command"; }
inline const char* const kPolicyTopic = "fuzzyrl/policy";
inline const char* const kControllerStatusTopic = "fuzzyrl/controller/status";

}  // namespace fuzzyrl::dds
