// Cart-pole control steps per second on one core, for the default 10 RK4 substeps
// and for finer sub-stepping (the accuracy/cost trade-off in docs/notes/cartpole.md).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "plants/cartpole/cartpole_plant.hpp"

namespace {

using fuzzyrl::plants::CartPoleParams;
using fuzzyrl::plants::CartPolePlant;

void BM_CartpoleStep(benchmark::State& bench) {
  CartPoleParams params;
  params.substeps = static_cast<int>(bench.range(0));
  const CartPolePlant plant(params);
  auto state = plant.make_state();
  plant.reset(*state, 1);
  std::array<double, 4> obs{};
  long i = 0;
  for (auto _ : bench) {
    const double force = 30.0 * std::sin(0.1 * static_cast<double>(i++));
    benchmark::DoNotOptimize(plant.step(*state, std::span<const double>(&force, 1), obs));
    benchmark::DoNotOptimize(obs);
  }
  bench.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CartpoleStep)->Arg(10)->Arg(20)->Arg(40);

void BM_CartpoleMakeState(benchmark::State& bench) {
  const CartPolePlant plant;
  for (auto _ : bench) benchmark::DoNotOptimize(plant.make_state());
}
BENCHMARK(BM_CartpoleMakeState);

}  // namespace

BENCHMARK_MAIN();
