#pragma once
// JSON from outside with a bound on its nesting depth. nlohmann's parser does not
// recurse, but dump(), comparison and the readers that walk a document do, so a
// document nesting 100,000 arrays (200 KB) overflows the stack wherever it is walked
// later (a policy's provenance is dumped, a model's training record copied). Every
// reader of a file or message parses through parse_bounded_json(), which refuses
// deeper documents while parsing.
//
// Header-only; include it only where nlohmann_json is linked. Thread-safe (no state).
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "rt_controller/policy/input_file.hpp"

namespace fuzzyrl::policy {

// Deep enough for every file the project writes (the deepest, a FGPRL front, nests 8).
inline constexpr int kMaxJsonDepth = 64;

struct JsonTooDeep : std::runtime_error {
  explicit JsonTooDeep(int max_depth)
      : std::runtime_error("JSON nests deeper than " + std::to_string(max_depth) + " levels") {}
};

// Parses `text` (after a UTF-8 byte-order mark, if any); throws JsonTooDeep past `max_depth` levels of objects and arrays, and
// nlohmann's parse_error / out_of_range for malformed JSON as Json::parse does.
template <typename Json = nlohmann::json>
Json parse_bounded_json(std::string_view text, int max_depth = kMaxJsonDepth) {
  return Json::parse(without_utf8_bom(text), [max_depth](int depth, typename Json::parse_event_t event, Json&) {
    if (depth > max_depth ||
        (depth == max_depth && (event == Json::parse_event_t::object_start || event == Json::parse_event_t::array_start))) {
      throw JsonTooDeep(max_depth);
    }
    return true;
  });
}

}  // namespace fuzzyrl::policy
