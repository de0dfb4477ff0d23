#pragma once
// Policy files: JSON with format name "fuzzyrl.policy" and format_version 1
// (docs/formats/policy.md). Reading validates against the plant the file names, so a
// Policy returned here is ready to compile.
//
// Thread contract: pure functions (file I/O aside); any non-RT thread. They allocate
// and throw.
#include <string>
#include <string_view>

#include "rt_controller/policy/policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {

inline constexpr const char* kPolicyFormat = "fuzzyrl.policy";
inline constexpr int kPolicyFormatVersion = 1;

// Parses and validates. Throws ValidationError naming the field path (or, for
// malformed JSON, the line and column) and the reason.
Policy parse_policy(std::string_view text, const Limits& limits = {});

// Reads a file (refusing files over limits.max_file_bytes before reading them) and
// parses it. ValidationError messages are prefixed with the file name.
Policy read_policy_file(const std::string& path, const Limits& limits = {});

// The document; doubles are written so that they read back bit-exact.
std::string to_json(const Policy& policy);

// Writes to_json(policy) to `path`; throws std::runtime_error naming the file if it cannot.
void write_policy_file(const Policy& policy, const std::string& path);

}  // namespace fuzzyrl::policy
