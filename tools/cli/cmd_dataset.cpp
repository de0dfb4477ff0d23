// `fuzzyrl dataset`: the paper's batch data sets (plants/dataset/dataset.hpp).
//   fuzzyrl dataset --plant cartpole|ib --out FILE.csv [--seed S]
//                   [--trajectories N] [--steps N] [--per-setpoint N] [--threads N] [--json]
// The paper's protocol is the default; a progress line goes to stderr. The file is
// written beside its final name and renamed at the end, so a failed run leaves no
// half-written data set behind.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "plants/registry.hpp"
#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

struct DatasetOptions {
  std::string plant;
  std::string out;
  std::uint64_t seed = 1;
  int trajectories = 0, steps = 0, per_setpoint = 0;  // 0 = not given: the protocol's value
  int threads = 0;
  bool json = false;
};

plants::DatasetConfig make_config(const DatasetOptions& o) {
  plants::DatasetConfig config;
  try {
    config = plants::paper_dataset_config(o.plant);
  } catch (const std::invalid_argument& e) {
    throw UserError(std::string("--plant: ") + e.what());
  }
  config.seed = o.seed;
  if (o.trajectories > 0) config.trajectories = o.trajectories;
  if (o.steps > 0) config.steps = o.steps;
  if (o.per_setpoint > 0) {
    if (config.setpoints.empty()) throw UserError("--per-setpoint applies only to --plant ib");
    config.per_setpoint = o.per_setpoint;
  }
  config.threads = o.threads;
  return config;
}

// Progress on stderr, one line rewritten in place; only on whole-percent changes.
std::function<void(double)> progress_printer(const std::string& plant) {
  auto last = std::make_shared<int>(-1);
  return [plant, last](double fraction) {
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == *last) return;
    *last = percent;
    std::fprintf(stderr, "\rdataset %s: %3d%%", plant.c_str(), percent);
    if (fraction >= 1.0) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

void run(const DatasetOptions& o) {
  const plants::DatasetConfig config = make_config(o);
  const std::string tmp = o.out + ".part";
  const auto start = std::chrono::steady_clock::now();
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw UserError("--out: cannot write '" + o.out + "'");
    try {
      plants::generate_dataset(config, out, progress_printer(config.plant));
    } catch (const std::invalid_argument& e) {
      std::filesystem::remove(tmp);
      throw UserError(e.what());
    } catch (...) {
      std::filesystem::remove(tmp);
      throw;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o.out, ec);
  if (ec) throw UserError("--out: cannot rename '" + tmp + "' to '" + o.out + "': " + ec.message());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long rows = static_cast<long>(config.trajectories) * config.steps;
  if (o.json) {
    const nlohmann::json j{{"plant", config.plant},           {"out", o.out},   {"rows", rows},
                           {"trajectories", config.trajectories}, {"steps", config.steps},
                           {"seed", config.seed},             {"seconds", seconds}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("wrote %s: %ld rows (%d trajectories x %d steps) of %s, seed %llu, in %.2f s\n", o.out.c_str(), rows,
                config.trajectories, config.steps, config.plant.c_str(),
                static_cast<unsigned long long>(config.seed), seconds);
  }
}

const Registrar kRegistrar{"dataset", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("dataset", "Generate a batch data set with the paper's protocol (CSV)");
  auto o = std::make_shared<DatasetOptions>();
  cmd->add_option("--plant", o->plant, "cartpole (100 x 100 steps), ib (10 setpoints x 10 x 1000 steps) or mountaincar (100 x 100 steps)")
      ->required()
      ->check(CLI::IsMember(plants::plant_names()));
  cmd->add_option("--out", o->out, "Output CSV file")->required();
  cmd->add_option("--seed", o->seed, "Master seed (same seed, same file)");
  cmd->add_option("--trajectories", o->trajectories, "Number of trajectories (default: cart-pole 100, ib 100; ib: setpoints cycle every --per-setpoint)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--steps", o->steps, "Steps per trajectory (default: cart-pole 100, ib 1000)")->check(CLI::Range(1, 100000000));
  cmd->add_option("--per-setpoint", o->per_setpoint, "ib: trajectories per setpoint (default 10)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--threads", o->threads, "Worker threads, 0 = all cores (the output does not depend on it)")
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
