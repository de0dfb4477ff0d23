// bench_policy: our single-state and batched evaluation against fuzzylite's library on
// the same policies: 2, 4, 8, 32 rules over 4 and 12 inputs (every rule reads every
// input, one rule base, as FPSRL's structures). fuzzylite runs the engine imported from
// our own FLL export, with its variables looked up once (not by name per state).
//
// Items per second = states per second. Targets (issue 2): single state, 4 rules over 4
// inputs, under 100 ns; batched at least 20x fuzzylite's per-state throughput.
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/export.hpp"
#include "rt_controller/policy/random_policy.hpp"

namespace {

using namespace fuzzyrl::policy;

constexpr std::size_t kBatch = 1024;

// A plant of `inputs` inputs x0.. and one action in [-1, 1].
const PlantSpec& spec_with(int inputs) {
  static PlantSpec four, twelve;
  PlantSpec& spec = inputs == 4 ? four : twelve;
  if (spec.inputs.empty()) {
    // (append, not "x" + to_string: GCC 12 warns falsely with -Wrestrict on the latter)
    spec.name = std::string("bench").append(std::to_string(inputs));
    for (int i = 0; i < inputs; ++i) spec.inputs.push_back(std::string("x").append(std::to_string(i)));
    spec.actions = {ActionSpec{"u", -1.0, 1.0, ""}};
  }
  return spec;
}

Policy bench_policy(int rules, int inputs) {
  RandomPolicyOptions options;
  options.rules_per_base = static_cast<std::size_t>(rules);
  options.inputs_per_rule = 0;  // every input
  Policy policy = random_policy(spec_with(inputs), 2018, options);
  return policy;
}

std::vector<double> random_states(std::size_t n, int inputs) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<double> states(n * static_cast<std::size_t>(inputs));
  for (double& s : states) s = u(rng);
  return states;
}

void BM_Single(benchmark::State& state) {
  const int rules = static_cast<int>(state.range(0));
  const int inputs = static_cast<int>(state.range(1));
  const CompiledPolicy compiled = CompiledPolicy::compile(bench_policy(rules, inputs), spec_with(inputs));
  const std::vector<double> states = random_states(kBatch, inputs);
  double action = 0.0;
  std::size_t i = 0;
  for (auto _ : state) {
    compiled.evaluate(std::span<const double>(states.data() + i * static_cast<std::size_t>(inputs),
                                              static_cast<std::size_t>(inputs)),
                      std::span<double>(&action, 1));
    benchmark::DoNotOptimize(action);
    i = (i + 1) % kBatch;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_Batch(benchmark::State& state) {
  const int rules = static_cast<int>(state.range(0));
  const int inputs = static_cast<int>(state.range(1));
  const CompiledPolicy compiled = CompiledPolicy::compile(bench_policy(rules, inputs), spec_with(inputs));
  const std::vector<double> states = random_states(kBatch, inputs);
  std::vector<double> actions(kBatch);
  std::vector<double> scratch(compiled.batch_scratch_size(kBatch));
  for (auto _ : state) {
    compiled.evaluate_batch(states.data(), kBatch, static_cast<std::size_t>(inputs), actions.data(), scratch);
    benchmark::DoNotOptimize(actions.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kBatch));
}

// fuzzylite on the FLL export of the same policy (weighted average; the tanh and scaling
// it lacks cost a few ns and are left out in its favour).
void BM_Fuzzylite(benchmark::State& state) {
  const int rules = static_cast<int>(state.range(0));
  const int inputs = static_cast<int>(state.range(1));
  const Policy policy = bench_policy(rules, inputs);
  std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromString(export_fll(policy, spec_with(inputs))));
  std::vector<fl::InputVariable*> variables;
  for (int k = 0; k < inputs; ++k) variables.push_back(engine->getInputVariable(static_cast<std::size_t>(k)));
  fl::OutputVariable* output = engine->getOutputVariable(0);
  const std::vector<double> states = random_states(kBatch, inputs);
  std::size_t i = 0;
  for (auto _ : state) {
    const double* x = states.data() + i * static_cast<std::size_t>(inputs);
    for (int k = 0; k < inputs; ++k) variables[static_cast<std::size_t>(k)]->setValue(x[k]);
    engine->process();
    benchmark::DoNotOptimize(output->getValue());
    i = (i + 1) % kBatch;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"rules", "inputs"});
  for (int inputs : {4, 12}) {
    for (int rules : {2, 4, 8, 32}) b->Args({rules, inputs});
  }
}

BENCHMARK(BM_Single)->Apply(shapes);
BENCHMARK(BM_Batch)->Apply(shapes);
BENCHMARK(BM_Fuzzylite)->Apply(shapes);

}  // namespace

BENCHMARK_MAIN();
