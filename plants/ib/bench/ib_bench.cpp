// IB steps per second on one core: the model with each generator, and the Plant
// interface (own generator, action checks, observation write) as users call it.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "plants/ib/ib.hpp"
#include "plants/ib/ib_plant.hpp"

namespace {

using fuzzyrl::plants::IbFastRandom;
using fuzzyrl::plants::IbModel;
using fuzzyrl::plants::IbNumpyRandom;
using fuzzyrl::plants::IbState;

// A fixed table of uniform random actions, so action generation costs nothing.
std::vector<std::array<double, 3>> action_table() {
  IbFastRandom rng(7);
  std::vector<std::array<double, 3>> actions(4096);
  for (auto& a : actions) {
    for (double& x : a) x = 2.0 * rng.uniform() - 1.0;
  }
  return actions;
}

template <class Rng>
void BM_IbModelStep(benchmark::State& bench) {
  const IbModel model;
  Rng rng(1);
  IbState state;
  model.reset(state, 50.0, rng);
  const auto actions = action_table();
  std::size_t k = 0;
  for (auto _ : bench) {
    const auto& a = actions[k++ & 4095];
    model.step(state, a[0], a[1], a[2], rng);
    benchmark::DoNotOptimize(state.reward);
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_IbModelStep<IbFastRandom>)->Name("ib_model_step/fast_random");
BENCHMARK(BM_IbModelStep<IbNumpyRandom>)->Name("ib_model_step/numpy_random");

void BM_IbPlantStep(benchmark::State& bench) {
  const auto plant = fuzzyrl::plants::make_ib_plant({.setpoint = 50, .stationary = true});
  auto state = plant->make_state();
  plant->reset(*state, 1);
  const auto actions = action_table();
  std::array<double, 6> obs{};
  std::size_t k = 0;
  for (auto _ : bench) {
    const auto r = plant->step(*state, actions[k++ & 4095], obs);
    benchmark::DoNotOptimize(r.reward);
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_IbPlantStep)->Name("ib_plant_step");

}  // namespace

BENCHMARK_MAIN();
