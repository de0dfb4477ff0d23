// Fuzz target: golden-format IB trajectories (plants/ib/ib_golden.hpp read_ib_golden)
// and their replay through the IB port, as `fuzzyrl ib-replay` does: the recorded
// draws and actions drive the dynamics, stationary and non-stationary. A file is
// refused with an IbFormatError, and a replay ends with a report or an IbReplayError
// (a draw of the wrong kind or value); no other exception type, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>

#include "plants/ib/ib_golden.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace fuzzyrl;

namespace {

// Longer replays find nothing the first steps do not, and cost time per input.
constexpr std::size_t kMaxReplayRows = 2000;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  plants::IbGoldenFile file;
  try {
    file = plants::read_ib_golden(in, "fuzz.csv");
  } catch (const plants::IbFormatError&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("read_ib_golden threw another type than IbFormatError: ") + e.what());
  }
  if (file.rows.empty()) fuzz::bug("read_ib_golden returned no rows");
  if (file.rows.size() > kMaxReplayRows) return 0;
  // ib-replay takes the setpoint from the manifest or --setpoint, in [0, 100]; row 0
  // records it as p.
  double p0 = file.rows[0].state.empty() ? 50.0 : file.rows[0].state[0];
  if (!(p0 >= 0.0 && p0 <= 100.0)) p0 = 50.0;
  for (const bool stationary : {true, false}) {
    try {
      (void)plants::replay_ib_golden(file, p0, stationary);
    } catch (const plants::IbReplayError&) {
    } catch (const std::exception& e) {
      fuzz::bug(std::string("replay_ib_golden threw another type than IbReplayError: ") + e.what());
    }
  }
  return 0;
}
