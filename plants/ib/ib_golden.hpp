#pragma once
// Golden-format IB trajectories (../shared/reference/ib/README.md): reading the CSV,
// its manifest, and replaying it through IbModel with the recorded draws.
//
// Not real-time code: everything here allocates and throws. Thread contract: free
// functions without shared state, callable from any thread.
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "plants/ib/ib.hpp"
#include "plants/ib/ib_random.hpp"

namespace fuzzyrl::plants {

// A malformed golden or manifest file; the message names file, line and column.
class IbFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The draw columns in the order the reference draws (and the replay queues) them.
struct IbDrawColumn {
  const char* name;
  IbDrawKind kind;
};
const std::vector<IbDrawColumn>& ib_draw_columns();

// The recorded state columns ("p" ... "sp_len": the full state without "init").
const std::vector<std::string>& ib_golden_state_columns();
// Those of them that hold integers and must match exactly.
bool ib_is_integer_column(const std::string& name);

struct IbGoldenRow {
  long step = 0;
  double action[3] = {0, 0, 0};            // a_v, a_g, a_h as recorded (before clipping)
  std::vector<double> draws;               // per ib_draw_columns(), NaN = no draw
  std::vector<double> state;               // per ib_golden_state_columns()
};

struct IbGoldenFile {
  std::string path;
  std::vector<IbGoldenRow> rows;  // row i has step i
};

// Reads a golden CSV. Throws IbFormatError naming the line and column on a missing
// column, a field that is not a number, a NaN in a state column, a non-integer in
// an integer column, a wrong field count, or steps that do not run 0, 1, 2, ...
IbGoldenFile read_ib_golden(const std::string& path);
// The same from a stream (a UTF-8 byte-order mark before the header is skipped);
// `path` stands for the file in messages and in the result.
IbGoldenFile read_ib_golden(std::istream& in, const std::string& path);

// The recorded draws of all rows, tagged with their kinds, in replay order.
std::vector<IbDraw> ib_golden_draws(const IbGoldenFile& file);

// One line of manifest.csv.
struct IbManifestEntry {
  std::string file;
  double setpoint_initial = 0;
  bool stationary = true;
  unsigned long env_seed = 0;
};
// Looks up `file_name` in the manifest.csv at `manifest_path`; std::nullopt if the
// manifest does not exist or has no such line. Throws IbFormatError if malformed.
std::optional<IbManifestEntry> find_ib_manifest_entry(const std::string& manifest_path, const std::string& file_name);
// The same from a stream holding the manifest (`manifest_path` names it in messages);
// std::nullopt if it has no such line.
std::optional<IbManifestEntry> find_ib_manifest_entry(std::istream& in, const std::string& manifest_path,
                                                      const std::string& file_name);

struct IbReplayReport {
  std::size_t rows = 0;         // rows compared (constructor row included)
  double max_abs_err = 0.0;     // over every state column of every row
  std::string worst_column;     // where max_abs_err occurred ("" if all exact)
  long worst_step = -1;
  std::size_t draws_left = 0;   // recorded draws the port did not ask for
};

// The README's replay protocol: queue the recorded draws, construct with p0 (row 0),
// step with each row's action and compare every state column. Throws IbReplayError
// (from IbReplayRandom) on a draw-kind mismatch or a missing draw.
IbReplayReport replay_ib_golden(const IbGoldenFile& file, double p0, bool stationary);

// The optional seeded check: the same comparison, with IbNumpyRandom seeded from
// env_seed instead of the recorded draws (draws_left is 0).
IbReplayReport replay_ib_golden_seeded(const IbGoldenFile& file, double p0, bool stationary, std::uint32_t env_seed);

}  // namespace fuzzyrl::plants
