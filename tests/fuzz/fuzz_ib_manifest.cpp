// Fuzz target: the manifest.csv beside golden IB trajectories (plants/ib/ib_golden.hpp
// find_ib_manifest_entry), where `fuzzyrl ib-replay` looks up a file's setpoint, mode
// and seed. A manifest is refused with an IbFormatError (no other exception type) or
// gives no entry or the entry of the file asked for, with a seed in [0, 2^32).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <sstream>
#include <string>

#include "plants/ib/ib_golden.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::optional<plants::IbManifestEntry> entry;
  try {
    entry = plants::find_ib_manifest_entry(in, "manifest.csv", "ib_p050_random.csv");
  } catch (const plants::IbFormatError&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("find_ib_manifest_entry threw another type than IbFormatError: ") + e.what());
  }
  if (!entry) return 0;
  if (entry->file != "ib_p050_random.csv") fuzz::bug("returned the entry of '" + entry->file + "'");
  if (entry->env_seed > 4294967295UL) fuzz::bug("returned env_seed " + std::to_string(entry->env_seed));
  return 0;
}
