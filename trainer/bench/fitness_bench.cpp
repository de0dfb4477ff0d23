// Fitness engine throughput on the paper's workloads, and the FLOP rate of plain Eigen
// GEMMs in the same run. The engine's share of the machine is `fuzzyrl bench fitness`'s
// figure (against the engine's own kernel shapes, best of 5); the 256^3 GEMM here
// swings 4x between runs on this VM and is no stable "peak".
//
//   build/bin/trainer_fitness_bench                      (random networks of the
//       default architecture: the cost depends on the shapes, not the weights)
//   FUZZYRL_CARTPOLE_MODEL=m.json FUZZYRL_IB_MODEL=ib.json FUZZYRL_IB_DATA=ib.csv
//       build/bin/trainer_fitness_bench                  (trained models; one command line)
//
// Counters: evals/s = fitness evaluations (one policy over all start states),
// steps/s = model steps (one state, one step), GFLOP/s = network FLOPs per second.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <benchmark/benchmark.h>

#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::trainer {
namespace {

int all_threads() { return static_cast<int>(std::max(1U, std::thread::hardware_concurrency())); }

std::shared_ptr<const WorldModel> bench_model(const std::string& plant) {
  const char* path = std::getenv(plant == "cartpole" ? "FUZZYRL_CARTPOLE_MODEL" : "FUZZYRL_IB_MODEL");
  if (path != nullptr) return load_world_model(path, plant);
  const ModelTrainConfig config = default_train_config(plant);
  nlohmann::json nets;
  if (plant == "cartpole") {
    // The default layout (one joint network unless configured otherwise).
    if (config.cartpole_joint) {
      Network net = make_network(6, config.net.hidden, 4, OutputKind::kLinear, 7);
      net.out_scale.setConstant(0.05F);
      nets["d_state"] = network_to_json(net);
    } else {
      for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) {
        Network net = make_network(6, config.net.hidden, 1, OutputKind::kLinear, 7);
        net.out_scale(0) = 0.05F;
        nets[n] = network_to_json(net);
      }
    }
    nets["goal"] = network_to_json(make_network(6, config.net.hidden, 1, OutputKind::kLogistic, 8));
  } else {
    for (const char* n : {"c", "f"}) {
      Network net = make_network(186, config.net.hidden, 1, OutputKind::kLinear, 9);
      net.in_scale.setConstant(50.0F);
      net.out_mean(0) = 100.0F;
      net.out_scale(0) = 10.0F;
      nets[n] = network_to_json(net);
    }
  }
  const nlohmann::json j{{"format", kModelFormat}, {"format_version", kModelFormatVersion}, {"plant", plant}, {"networks", nets}};
  return parse_world_model(j.dump(), "bench", plant);
}

std::string ib_data_path() {
  if (const char* p = std::getenv("FUZZYRL_IB_DATA")) return p;
  static const std::string path = [] {
    const std::string p = "/tmp/fuzzyrl_bench_ib.csv";
    plants::DatasetConfig c;
    c.plant = "ib";
    c.trajectories = 4;
    c.steps = 120;
    c.setpoints = {20, 50, 80};
    c.per_setpoint = 1;
    std::ofstream out(p);
    plants::generate_dataset(c, out);
    return p;
  }();
  return path;
}

// FPSRL-shaped policies: 2 rules per action over 4 inputs (complexity 63 per action).
std::vector<policy::CompiledPolicy> policies(const policy::PlantSpec& spec, int n) {
  policy::RandomPolicyOptions o;
  if (spec.name == "ib") {
    o.inputs = {"f@0", "v@7", "c@13", "h@0", "c@0", "f@1", "c@15", "p@0", "h@4", "h@10"};
    o.center_low = 0;
    o.center_high = 100;
    o.sigma_low = 5;
    o.sigma_high = 50;
  }
  std::vector<policy::CompiledPolicy> out;
  for (int i = 0; i < n; ++i) out.push_back(policy::CompiledPolicy::compile(policy::random_policy(spec, 1 + static_cast<std::uint64_t>(i), o), spec));
  return out;
}

void fitness(benchmark::State& state, const std::string& plant) {
  const int n_policies = static_cast<int>(state.range(0));
  const int threads = state.range(1) == 0 ? all_threads() : static_cast<int>(state.range(1));
  const auto model = bench_model(plant);
  FitnessSetup setup;
  setup.plant = plant;
  setup.threads = threads;
  if (plant == "ib") setup.data_path = ib_data_path();
  auto engine = make_model_fitness_engine(setup, model);
  const auto pols = policies(engine->spec(), n_policies);
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& p : pols) ptrs.push_back(&p);
  std::vector<FitnessResult> out(pols.size());
  const ResolvedSetup r = resolve(setup);
  for (auto _ : state) {
    engine->evaluate(ptrs, out);
    benchmark::DoNotOptimize(out.data());
  }
  const double steps = static_cast<double>(n_policies) * r.n_states * r.horizon;
  state.counters["threads"] = threads;
  state.counters["evals/s"] = benchmark::Counter(static_cast<double>(n_policies), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["steps/s"] = benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP/s"] = benchmark::Counter(steps * model->flops_per_step() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_CartpoleFitness(benchmark::State& state) { fitness(state, "cartpole"); }
void BM_IbFitness(benchmark::State& state) { fitness(state, "ib"); }

// One model step of a block of n states (what one task does per time step), alone.
void model_step(benchmark::State& state, const std::string& plant) {
  const auto model = bench_model(plant);
  const int n = static_cast<int>(state.range(0));
  auto ws = model->make_workspace(n);
  std::vector<double> s(static_cast<std::size_t>(n) * model->state_size(), 0.2), nx(s.size()),
      a(static_cast<std::size_t>(n) * model->action_size(), 0.1), r(static_cast<std::size_t>(n));
  if (plant == "ib") {
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = 50.0;
  }
  for (auto _ : state) {
    model->step(*ws, n, s.data(), a.data(), nx.data(), r.data());
    benchmark::DoNotOptimize(nx.data());
  }
  state.counters["steps/s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP/s"] = benchmark::Counter(n * model->flops_per_step() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
void BM_CartpoleModelStep(benchmark::State& state) { model_step(state, "cartpole"); }
void BM_IbModelStep(benchmark::State& state) { model_step(state, "ib"); }

// The policy's batched evaluation of the same block, alone.
void policy_step(benchmark::State& state, const policy::PlantSpec& spec) {
  const auto pols = policies(spec, 1);
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<double> s(n * spec.inputs.size(), 0.3), a(n * spec.actions.size()), scratch(pols[0].batch_scratch_size(n));
  for (auto _ : state) {
    pols[0].evaluate_batch(s.data(), n, spec.inputs.size(), a.data(), scratch);
    benchmark::DoNotOptimize(a.data());
  }
  state.counters["states/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
void BM_CartpolePolicyBatch(benchmark::State& state) { policy_step(state, policy::cartpole_spec()); }
void BM_IbPolicyBatch(benchmark::State& state) { policy_step(state, policy::ib_spec()); }

// Plain Eigen float GEMM: (m x k) * (k x n), one thread.
void BM_EigenGemm(benchmark::State& state) {
  const auto m = state.range(0), k = state.range(1), n = state.range(2);
  MatrixF a = MatrixF::Random(m, k), b = MatrixF::Random(k, n), c(m, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * static_cast<double>(m * k * n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// Arguments: policies, threads (0 = all).
BENCHMARK(BM_CartpoleFitness)->Args({1, 1})->Args({1, 0})->Args({100, 1})->Args({100, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IbFitness)->Args({1, 1})->Args({1, 0})->Args({100, 1})->Args({100, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CartpoleModelStep)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IbModelStep)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CartpolePolicyBatch)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IbPolicyBatch)->Arg(50)->Unit(benchmark::kMicrosecond);
// A 64-wide hidden-layer product (64 x 64 times 64 x 50), the IB window input layer
// (64 x 186 times 186 x 50), and a large square one.
BENCHMARK(BM_EigenGemm)->Args({64, 64, 50})->Args({64, 186, 50})->Args({256, 256, 256})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fuzzyrl::trainer

BENCHMARK_MAIN();
