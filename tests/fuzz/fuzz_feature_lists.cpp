// Fuzz target: feature list files (trainer/fpsrl/fpsrl.hpp parse_feature_lists), the
// reader behind `fpsrl --features` and the trainer node's features_path, as
// `select-features --out` writes them. A file is refused with a std::runtime_error (no
// other exception type) or gives one list per action of a known plant, each naming
// inputs of that plant.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "tests/fuzz/fuzz_check.hpp"
#include "trainer/fpsrl/fpsrl.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  trainer::FeatureLists lists;
  try {
    lists = trainer::parse_feature_lists(text, "fuzz.json");
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_feature_lists threw another type than std::runtime_error: ") + e.what());
  }
  const policy::PlantSpec* spec = policy::find_plant_spec(lists.plant);
  if (spec == nullptr) fuzz::bug("accepted plant '" + lists.plant + "'");
  if (lists.per_action.size() != spec->actions.size()) fuzz::bug("not one list per action");
  for (const auto& names : lists.per_action) {
    for (const auto& name : names) {
      if (spec->input_index(name) < 0) fuzz::bug("accepted input '" + name + "'");
    }
  }
  return 0;
}
