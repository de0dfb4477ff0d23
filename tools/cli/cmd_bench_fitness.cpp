// `fuzzyrl bench fitness [--plant P] [--model M] [--policies N] [--threads T] [--json]`:
// the fitness engine's throughput on one batch (a swarm iteration's policies, every
// start state, the whole horizon), and the machine's rate for the engine's own network
// kernel measured in the same run, so their ratio is a share of this machine, not of a
// figure measured elsewhere.
//
// Without --model the networks are random with the default shapes of `fuzzyrl model
// train` (the cost depends on the shapes, not the weights; random networks have no data
// support, so no rollout is absorbed). With --model a trained model runs, absorbing
// included: its model steps/s counts the steps actually taken.
//
// Figures: evaluations/s (median over --repeats timed batches), model steps/s, network
// GFLOP/s (the networks' multiply-adds of the steps taken), and two references on one
// thread, each the best of 5 runs of the same networks' layers over 1,024 columns:
// `kernel` (the engine's own tile kernel with its activations: what the rollouts run)
// and `gemm` (a plain Eigen float GEMM of each layer's shape). The shares (per thread)
// say how much of those the rollouts keep.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tools/cli/command.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/model/ib_model.hpp"
#include "trainer/model/tile_mlp.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::cli {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

struct Options {
  std::string plant = "cartpole";
  std::string model;
  std::string data;
  std::string layout;  // random model: cart-pole joint|separate, IB features|window
  std::string hidden;  // random model: hidden widths, e.g. 16,16
  int policies = 100;
  int threads = 1;
  int states = 100;
  int horizon = 0;
  int repeats = 5;
  std::uint64_t seed = 1;
  bool json = false;
};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<int> parse_widths(const std::string& text) {
  std::vector<int> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    try {
      const int w = std::stoi(part);
      if (w < 1 || w > 4096) throw std::out_of_range("width");
      out.push_back(w);
    } catch (const std::exception&) {
      throw UserError("--hidden: '" + part + "' is not a width in [1, 4096]");
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (out.empty()) throw UserError("--hidden: give widths such as 32,32");
  return out;
}

// Random networks of the default (or given) shapes, as a model file in memory.
std::shared_ptr<const trainer::WorldModel> random_model(const Options& o, std::string& layout) {
  trainer::ModelTrainConfig config = trainer::default_train_config(o.plant);
  const std::vector<int> hidden = o.hidden.empty() ? config.net.hidden : parse_widths(o.hidden);
  json nets;
  json options;
  if (o.plant == "cartpole") {
    layout = o.layout.empty() ? (config.cartpole_joint ? "joint" : "separate") : o.layout;
    if (layout == "joint") {
      trainer::Network net = trainer::make_network(6, hidden, 4, trainer::OutputKind::kLinear, 7);
      net.out_scale.setConstant(0.05F);
      nets["d_state"] = trainer::network_to_json(net);
    } else if (layout == "separate") {
      for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) {
        trainer::Network net = trainer::make_network(6, hidden, 1, trainer::OutputKind::kLinear, 7);
        net.out_scale(0) = 0.05F;
        nets[n] = trainer::network_to_json(net);
      }
    } else {
      throw UserError("--layout: '" + layout + "' is not joint or separate (cart-pole)");
    }
    nets["goal"] = trainer::network_to_json(trainer::make_network(6, hidden, 1, trainer::OutputKind::kLogistic, 8));
  } else {
    layout = o.layout.empty() ? config.ib_inputs : o.layout;
    if (layout != "features" && layout != "window") throw UserError("--layout: '" + layout + "' is not features or window (IB)");
    const trainer::IbInputs inputs = trainer::ib_inputs_from_name(layout);
    const int n_in = trainer::ib_network_inputs(inputs, config.ib_lags);
    for (const char* n : {"c", "f"}) {
      trainer::Network net = trainer::make_network(n_in, hidden, 1, trainer::OutputKind::kLinear, 9);
      net.in_scale.setConstant(50.0F);
      net.out_mean(0) = layout == "window" ? 100.0F : 0.5F;
      net.out_scale(0) = layout == "window" ? 10.0F : 0.1F;
      nets[n] = trainer::network_to_json(net);
    }
    if (layout == "features") options = {{"inputs", "features"}, {"lags", config.ib_lags}};
  }
  json j{{"format", trainer::kModelFormat}, {"format_version", trainer::kModelFormatVersion}, {"plant", o.plant},
         {"networks", nets}};
  if (!options.is_null()) j["options"] = options;
  return trainer::parse_world_model(j.dump(), "random " + o.plant + " model", o.plant);
}

// IB start states come from a data set: a small one of the paper's kind in a temp file.
std::string ib_data(const Options& o) {
  if (!o.data.empty()) return o.data;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("fuzzyrl_bench_fitness_ib_" + std::to_string(::getpid()) + ".csv")).string();
  plants::DatasetConfig c;
  c.plant = "ib";
  c.trajectories = 2 * std::max(1, (2 * o.states + 70) / 71);
  c.steps = 100;
  c.setpoints = {20, 50, 80};
  c.per_setpoint = 2;
  c.seed = o.seed;
  std::ofstream out(path);
  if (!out) throw UserError("cannot write the IB start-state data set " + path);
  plants::generate_dataset(c, out);
  if (!out) throw UserError("cannot write the IB start-state data set " + path);
  return path;
}

// The networks of a model, as the model file holds them (their shapes and weights).
std::vector<trainer::Network> networks_of(const trainer::WorldModel& model, bool with_goal) {
  std::vector<trainer::Network> out;
  const json nets = model.networks_json();
  for (auto it = nets.begin(); it != nets.end(); ++it) {
    if (it.key() == "goal" && !with_goal) continue;
    out.push_back(trainer::network_from_json(it.value(), "model network " + it.key()));
  }
  return out;
}

// Best of 5 runs (each ~0.2 s) of `fn(reps)` doing `flops` per repetition, in GFLOP/s.
template <typename Fn>
double best_rate(double flops, Fn fn) {
  int reps = 1;
  for (;;) {  // calibrate to ~0.2 s per run
    const auto t0 = Clock::now();
    fn(reps);
    const double s = seconds_since(t0);
    if (s > 0.05 || reps > (1 << 24)) {
      reps = std::max(1, static_cast<int>(reps * 0.2 / std::max(s, 1e-9)));
      break;
    }
    reps *= 4;
  }
  double best = 0;
  for (int run = 0; run < 5; ++run) {
    const auto t0 = Clock::now();
    fn(reps);
    best = std::max(best, flops * reps / seconds_since(t0) * 1e-9);
  }
  return best;
}

// The engine's kernel on the model's networks (every model steps its networks in
// tiles), 1,024 columns, one thread.
double kernel_rate(const std::vector<trainer::Network>& nets) {
  constexpr int kColumns = 1024;
  double flops = 0;
  std::vector<trainer::FusedNetwork> fused;
  for (const auto& n : nets) {
    fused.emplace_back(n);
    flops += fused.back().flops_per_sample() * kColumns;
  }
  std::vector<trainer::TileNetwork> tile;
  std::size_t scratch = 0;
  int width = 0;
  for (const auto& f : fused) {
    tile.emplace_back(f);
    scratch = std::max(scratch, tile.back().scratch_floats());
    width = std::max({width, f.inputs(), f.outputs()});
  }
  constexpr int kT = trainer::TileNetwork::kTile;
  std::vector<float> in(static_cast<std::size_t>(width) * kColumns, 0.3F), buf(scratch),
      out(static_cast<std::size_t>(width) * kT);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.001F * static_cast<float>(i % 997);
  return best_rate(flops, [&](int reps) {
    for (int r = 0; r < reps; ++r) {
      for (int t = 0; t < kColumns / kT; ++t) {
        for (const auto& net : tile) net.forward_tile(in.data() + static_cast<std::ptrdiff_t>(t) * width * kT, buf.data(), out.data());
      }
    }
  });
}

// A plain Eigen float GEMM of each layer's shape (rows x inputs times inputs x 1,024).
double gemm_rate(const std::vector<trainer::Network>& nets) {
  constexpr int kColumns = 1024;
  std::vector<trainer::MatrixF> w, x, y;
  double flops = 0;
  for (const auto& n : nets) {
    for (const auto& layer : n.layers) {
      w.push_back(trainer::MatrixF::Random(layer.weight.rows(), layer.weight.cols()));
      x.push_back(trainer::MatrixF::Random(layer.weight.cols(), kColumns));
      y.emplace_back(layer.weight.rows(), kColumns);
      flops += 2.0 * static_cast<double>(layer.weight.size()) * kColumns;
    }
  }
  return best_rate(flops, [&](int reps) {
    for (int r = 0; r < reps; ++r) {
      for (std::size_t i = 0; i < w.size(); ++i) y[i].noalias() = w[i] * x[i];
    }
  });
}

void run(const Options& o) {
  if (o.plant != "cartpole" && o.plant != "ib") throw UserError("--plant: '" + o.plant + "' is not cartpole or ib");
  std::string layout = "trained";
  std::shared_ptr<const trainer::WorldModel> model;
  try {
    model = o.model.empty() ? random_model(o, layout) : trainer::load_world_model(o.model, o.plant);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  trainer::FitnessSetup setup;
  setup.plant = o.plant;
  setup.threads = o.threads;
  setup.n_states = o.states;
  setup.horizon = o.horizon;
  setup.seed = o.seed;
  if (o.plant == "ib") setup.data_path = ib_data(o);
  // A generated start-state file is removed when the command ends, however it ends.
  struct RemoveGenerated {
    std::string path;
    ~RemoveGenerated() {
      if (!path.empty()) std::filesystem::remove(path);
    }
  } generated{o.plant == "ib" && o.data.empty() ? setup.data_path : std::string()};
  std::unique_ptr<trainer::FitnessEngine> engine;
  try {
    engine = trainer::make_model_fitness_engine(setup, model);
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
  const trainer::ResolvedSetup r = trainer::resolve(setup);

  // FPSRL-shaped policies: 2 rules per action over 4 inputs (the paper's smallest class).
  policy::RandomPolicyOptions po;
  if (o.plant == "ib") {
    po.inputs = {"f@0", "v@7", "c@13", "h@0", "c@0", "f@1", "c@15", "p@0", "h@4", "h@10"};
    po.center_low = 0;
    po.center_high = 100;
    po.sigma_low = 5;
    po.sigma_high = 50;
  }
  std::vector<policy::CompiledPolicy> pols;
  for (int i = 0; i < o.policies; ++i) {
    pols.push_back(policy::CompiledPolicy::compile(
        policy::random_policy(engine->spec(), trainer::child_seed(o.seed, trainer::SeedStream::kBenchPolicy, static_cast<std::uint64_t>(i)), po),
        engine->spec()));
  }
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& p : pols) ptrs.push_back(&p);
  std::vector<trainer::FitnessResult> out(pols.size());

  std::fprintf(stderr, "bench fitness: %s, %s model, %d policies x %d states x %d steps, %d thread(s)\n", o.plant.c_str(),
               layout.c_str(), o.policies, r.n_states, r.horizon, r.threads);
  engine->evaluate(ptrs, out);  // warm-up: workspaces reach their size
  std::vector<double> times;
  std::vector<double> steps;
  for (int k = 0; k < o.repeats; ++k) {
    const std::uint64_t s0 = engine->model_steps();
    const auto t0 = Clock::now();
    engine->evaluate(ptrs, out);
    times.push_back(seconds_since(t0));
    steps.push_back(static_cast<double>(engine->model_steps() - s0));
    std::fprintf(stderr, "bench fitness: batch %d of %d: %.3f s\n", k + 1, o.repeats, times.back());
  }
  std::vector<std::size_t> order(times.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return times[a] < times[b]; });
  const std::size_t med = order[order.size() / 2];
  const double t = times[med];
  const double evals_s = o.policies / t;
  const double steps_s = steps[med] / t;
  const double gflops = steps_s * model->flops_per_step() * 1e-9;

  const bool with_goal = model->flops_per_step() > 0 && o.plant == "cartpole" &&
                         model->options_json().value("reward", std::string("exact")) != "exact";
  const std::vector<trainer::Network> nets = networks_of(*model, with_goal);
  std::fprintf(stderr, "bench fitness: the network kernel and GEMM alone (best of 5 each)\n");
  const double kernel = kernel_rate(nets);
  const double gemm = gemm_rate(nets);

  const json result{{"command", "bench fitness"},
                    {"plant", o.plant},
                    {"model", o.model.empty() ? json("random") : json(o.model)},
                    {"layout", layout},
                    {"engine", "column"},
                    {"policies", o.policies},
                    {"states", r.n_states},
                    {"horizon", r.horizon},
                    {"threads", r.threads},
                    {"repeats", o.repeats},
                    {"batch_seconds", times},
                    {"evaluations_per_s", evals_s},
                    {"model_steps_per_s", steps_s},
                    {"flops_per_step", model->flops_per_step()},
                    {"network_gflops", gflops},
                    {"network_gflops_per_thread", gflops / r.threads},
                    {"kernel_gflops_best_of_5", kernel},
                    {"gemm_gflops_best_of_5", gemm},
                    {"share_of_kernel", gflops / r.threads / kernel},
                    {"share_of_gemm", gflops / r.threads / gemm}};
  if (o.json) {
    std::printf("%s\n", result.dump(2).c_str());
    return;
  }
  std::printf("fitness engine (%s engine), %s, %s model, %d policies x %d states x %d steps, %d thread(s)\n",
              "column", o.plant.c_str(), layout.c_str(), o.policies, r.n_states,
              r.horizon, r.threads);
  std::printf("  evaluations/s      %10.1f   (median of %d batches)\n", evals_s, o.repeats);
  std::printf("  model steps/s      %10.3e\n", steps_s);
  std::printf("  network GFLOP/s    %10.1f   (%.1f per thread)\n", gflops, gflops / r.threads);
  std::printf("  kernel alone       %10.1f GFLOP/s on one thread (best of 5)  share per thread %.2f\n", kernel,
              gflops / r.threads / kernel);
  std::printf("  Eigen GEMM alone   %10.1f GFLOP/s on one thread (best of 5)  share per thread %.2f\n", gemm,
              gflops / r.threads / gemm);
}

const Registrar kRegistrar{"bench fitness", [](CLI::App& app) {
  CLI::App* bench = bench_group(app);
  auto* cmd = bench->add_subcommand("fitness", "Fitness engine throughput and its share of this machine's network kernel");
  auto o = std::make_shared<Options>();
  cmd->add_option("--plant", o->plant, "cartpole or ib (default cartpole)");
  cmd->add_option("--model", o->model, "trained model file (default: random networks of the default shapes)");
  cmd->add_option("--data", o->data, "IB: data set with the start states (default: a small generated one)");
  cmd->add_option("--layout", o->layout,
                  "random model: cart-pole joint or separate (the paper's 4 networks), IB features or window "
                  "(default: what `fuzzyrl model train` makes)");
  cmd->add_option("--hidden", o->hidden, "random model: hidden widths, e.g. 16,16 (default: the plant's)");
  cmd->add_option("--policies", o->policies, "policies in the batch (default 100, a swarm iteration)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--threads", o->threads, "engine threads (default 1; 0 = all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--states", o->states, "start states (default 100)")->check(CLI::Range(1, 100000));
  cmd->add_option("--horizon", o->horizon, "steps per rollout (default: the paper's, cart-pole 500, IB 100)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--repeats", o->repeats, "timed batches; the median is reported (default 5)")->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", o->seed, "seed of the policies and start states (default 1)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
