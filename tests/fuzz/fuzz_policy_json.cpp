// Fuzz target: policy files (rt_controller/policy/policy_json.hpp), the reader behind
// `policy validate|show|eval`, `evaluate`, `hil run` and the controller's policy_file.
// A document is either refused with a ValidationError (no other exception type) or
// gives a policy that validates, writes back and reads back to the same document
// (round trip), compiles, computes finite actions in range (fuzz_check.hpp), and
// renders and exports (FLL, FCL) as `policy show` and `policy export` do.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>

#include "rt_controller/policy/export.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/render.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  policy::Policy p;
  try {
    p = policy::parse_policy(text);
  } catch (const policy::ValidationError&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_policy threw another type than ValidationError: ") + e.what());
  }
  const policy::PlantSpec* spec = policy::find_plant_spec(p.plant);
  if (spec == nullptr) fuzz::bug("parse_policy accepted unknown plant '" + p.plant + "'");
  if (auto error = policy::validation_error(p, *spec)) fuzz::bug("parse_policy returned an invalid policy: " + *error);

  // Round trip: what to_json writes reads back to the same document.
  std::string written;
  try {
    written = policy::to_json(p);
    const std::string again = policy::to_json(policy::parse_policy(written));
    if (again != written) fuzz::bug("policy round trip changed the document:\n" + written + "\nvs\n" + again);
  } catch (const std::exception& e) {
    fuzz::bug(std::string("a parsed policy does not round-trip: ") + e.what() + "\n" + written);
  }
  fuzz::check_evaluates_finitely(p, *spec);

  // What `policy show` and `policy export` do with the file (export refuses only a
  // uniform_random policy, which has no rules).
  try {
    (void)policy::render_text(p, *spec);
    (void)policy::render_json(p, *spec);
    if (p.kind == policy::PolicyKind::kFuzzy) {
      (void)policy::export_fll(p, *spec);
      (void)policy::export_fcl(p, *spec);
    }
  } catch (const std::exception& e) {
    fuzz::bug(std::string("a valid policy does not render or export: ") + e.what());
  }
  return 0;
}
