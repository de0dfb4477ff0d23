// Fuzz target: world-model files (trainer/model/world_model.hpp parse_world_model), the
// reader behind `evaluate`, `fpsrl --model`, `fgprl --model` and `model eval`: the
// cart-pole models (joint or four networks, options) and the IB models (window or
// feature inputs). A file is refused with a std::runtime_error (no other exception
// type) or gives a model that writes back and reads back to the same file, and whose
// step (and column step, the fitness engine's) runs on two states without a
// sanitizer report. The values it predicts are not checked: a model may predict
// anything, and the fitness treats a non-finite state as a failure.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_check.hpp"
#include "trainer/model/world_model.hpp"

using namespace fuzzyrl;

namespace {

void run_steps(const trainer::WorldModel& model) {
  constexpr int n = 2;
  const std::size_t s = model.state_size();
  const std::size_t a = model.action_size();
  std::vector<double> states(n * s), actions(n * a), next(n * s), rewards(n);
  for (std::size_t i = 0; i < s; ++i) states[s + i] = 0.25 * static_cast<double>(i % 7) + 10.0 * static_cast<double>(i % 3);
  for (std::size_t i = 0; i < a; ++i) actions[a + i] = 0.5;
  auto ws = model.make_workspace(n);
  model.step(*ws, n, states.data(), actions.data(), next.data(), rewards.data());
  for (int i = 0; i < n; ++i) {
    (void)model.in_goal(next.data() + i * static_cast<int>(s));
    (void)model.absorbed(next.data() + i * static_cast<int>(s));
  }
  if (!model.has_column_step()) return;
  std::vector<std::vector<double>> columns(model.column_state_size(), std::vector<double>(n));
  std::vector<double*> vars(columns.size());
  for (std::size_t v = 0; v < columns.size(); ++v) vars[v] = columns[v].data();
  for (std::size_t v = 0; v < s; ++v) {
    for (int i = 0; i < n; ++i) vars[model.column_of(v)][i] = states[static_cast<std::size_t>(i) * s + v];
  }
  model.init_columns(n, vars.data());
  std::vector<std::vector<double>> action_columns(a, std::vector<double>(n, 0.5));
  std::vector<const double*> action_ptrs(a);
  for (std::size_t j = 0; j < a; ++j) action_ptrs[j] = action_columns[j].data();
  std::vector<unsigned char> absorbed(n);
  model.step_columns(*ws, n, vars.data(), action_ptrs.data(), rewards.data(), absorbed.data());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::unique_ptr<trainer::WorldModel> model;
  try {
    model = trainer::parse_world_model(text, "fuzz.json");
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::exception& e) {
    fuzz::bug(std::string("parse_world_model threw another type than std::runtime_error: ") + e.what());
  }
  if (model->plant() != "cartpole" && model->plant() != "ib") fuzz::bug("accepted plant '" + model->plant() + "'");

  std::string written;
  try {
    written = trainer::world_model_to_json(*model);
    const std::string again = trainer::world_model_to_json(*trainer::parse_world_model(written, "written.json"));
    if (again != written) fuzz::bug("model round trip changed the file");
  } catch (const std::exception& e) {
    fuzz::bug(std::string("a parsed model does not round-trip: ") + e.what());
  }
  run_steps(*model);
  return 0;
}
