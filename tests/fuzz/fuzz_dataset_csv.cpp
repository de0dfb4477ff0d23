// Fuzz target: data set CSV files (plants/dataset/dataset.hpp read_dataset) and the
// checks the trainer runs on them before use (trainer/model/world_model.hpp
// check_dataset, trajectories, the model state of every row). A file is refused with
// a std::runtime_error or gives a rectangular table of finite values of a known plant.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "plants/dataset/dataset.hpp"
#include "tests/fuzz/fuzz_check.hpp"
#include "trainer/model/world_model.hpp"

using namespace fuzzyrl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  plants::Dataset d;
  try {
    d = plants::read_dataset(in, "fuzz.csv");
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("read_dataset threw another type than std::runtime_error: ") + e.what());
  }
  if (d.plant != "cartpole" && d.plant != "ib") fuzz::bug("read_dataset accepted plant '" + d.plant + "'");
  if (d.rows == 0 || d.values.size() != d.rows * d.columns.size()) fuzz::bug("read_dataset returned a ragged table");
  for (const double v : d.values) {
    if (!std::isfinite(v)) fuzz::bug("read_dataset returned a non-finite value");
  }

  try {
    trainer::check_dataset(d, d.plant, "fuzz.csv", 1);
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("check_dataset threw another type than std::runtime_error: ") + e.what());
  }
  const std::size_t state_size = d.plant == "cartpole" ? 4 : policy::ib_spec().inputs.size();
  std::vector<double> state(state_size);
  for (const auto& t : trainer::trajectories(d)) {
    if (t.begin >= t.end || t.end > d.rows) fuzz::bug("trajectories() returned a bad row range");
    for (std::size_t r = t.begin; r < t.end; ++r) trainer::model_state_of_row(d.plant, d, r, t.begin, state.data());
  }
  return 0;
}
