// `fuzzyrl model train|eval|equations`: learn a world model from a data set, measure
// it, or write the cart-pole's own equations as a model file (the true dynamics at the
// model engine's speed, trainer/model/cartpole_equations.hpp).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "plants/registry.hpp"
#include "tools/cli/command.hpp"
#include "trainer/model/cartpole_equations.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::cli {
namespace {

struct TrainOptions {
  std::string plant;
  std::string data;
  std::string out;
  std::uint64_t seed = 1;
  int epochs = 0;
  int threads = 0;
  std::string hidden;          // "32,32"; empty => the plant's default
  std::string cartpole_nets = "joint";
  std::string cartpole_reward = "exact";
  double support_margin = 0.1;
  bool json = false;
};

struct EquationsOptions {
  std::string plant = "cartpole";
  std::string out;
  int substeps = 10;
  bool json = false;
};

struct EvalOptions {
  std::string model;
  std::string data;
  int horizon = 0;
  bool json = false;
};

plants::Dataset load_data(const std::string& path) {
  try {
    return plants::read_dataset(path);
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
}

// "32,32" -> {32, 32}: hidden layer widths, each in [1, 1024].
std::vector<int> parse_hidden(const std::string& text) {
  std::vector<int> widths;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    int w = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), w);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || w < 1 || w > 1024) {
      throw UserError("--hidden: '" + text + "' is not a comma-separated list of widths in [1, 1024]");
    }
    widths.push_back(w);
    pos = comma + 1;
  }
  return widths;
}

void run_train(const TrainOptions& o) {
  if (plants::find_plant_info(o.plant) == nullptr) {
    throw UserError("--plant: '" + o.plant + "' is not one of " + plants::known_plant_names());
  }
  const plants::Dataset data = load_data(o.data);
  trainer::ModelTrainConfig config = trainer::default_train_config(o.plant);
  config.seed = o.seed;
  config.threads = o.threads;
  if (o.epochs > 0) config.net.max_epochs = o.epochs;
  if (!o.hidden.empty()) config.net.hidden = parse_hidden(o.hidden);
  if (o.cartpole_nets != "joint" && o.cartpole_nets != "separate") {
    throw UserError("--cartpole-networks: '" + o.cartpole_nets + "' is neither joint nor separate");
  }
  config.cartpole_joint = o.cartpole_nets == "joint";
  try {
    config.cartpole_reward = trainer::cartpole_reward_from_name(o.cartpole_reward);
  } catch (const std::runtime_error& e) {
    throw UserError(std::string("--cartpole-reward: ") + e.what());
  }
  config.support_margin = o.support_margin;
  try {
    trainer::check_dataset(data, o.plant, o.data);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "model train: %s, %zu rows, seed %llu\n", o.plant.c_str(), data.rows,
               static_cast<unsigned long long>(o.seed));
  const auto model = trainer::train_world_model(data, o.data, config, [](const std::string& line) {
    std::fprintf(stderr, "model train: %s\n", line.c_str());
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  model->training["seconds"] = seconds;
  trainer::save_world_model(*model, o.out);
  std::fprintf(stderr, "model train: wrote %s (%.1f s)\n", o.out.c_str(), seconds);
  if (o.json) {
    nlohmann::json j{{"model", o.out}, {"plant", o.plant}, {"seconds", seconds}, {"training", model->training}};
    std::printf("%s\n", j.dump().c_str());
  }
}

void run_equations(const EquationsOptions& o) {
  if (o.plant != "cartpole") {
    throw UserError("--plant: the equations model is the cart-pole's (its plant's equations of motion), got '" + o.plant +
                    "'");
  }
  std::unique_ptr<trainer::WorldModel> model;
  try {
    model = trainer::make_cartpole_equations_model(o.substeps);
  } catch (const std::invalid_argument& e) {
    throw UserError(std::string("--substeps: ") + e.what());
  }
  model->training = {{"dynamics", "the cart-pole's equations of motion, RK4 at " + std::to_string(o.substeps) +
                                      " steps per control period (plants/cartpole/cartpole_plant.hpp's constants)"}};
  try {
    trainer::save_world_model(*model, o.out);
  } catch (const std::runtime_error& e) {
    throw UserError(std::string("--out: ") + e.what());
  }
  std::fprintf(stderr, "model equations: wrote %s (cart-pole equations, %d RK4 steps per period)\n", o.out.c_str(),
               o.substeps);
  if (o.json) std::printf("%s\n", nlohmann::json{{"model", o.out}, {"plant", o.plant}, {"substeps", o.substeps}}.dump().c_str());
}

void run_eval(const EvalOptions& o) {
  std::unique_ptr<trainer::WorldModel> model;
  try {
    model = trainer::load_world_model(o.model);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  const plants::Dataset data = load_data(o.data);
  nlohmann::json result;
  try {
    trainer::check_dataset(data, model->plant(), o.data, 2);
    result = trainer::evaluate_world_model(*model, data, o.horizon);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
  result["model"] = o.model;
  result["data"] = o.data;
  if (o.json) {
    std::printf("%s\n", result.dump().c_str());
    return;
  }
  std::printf("%s model %s on %s (%s rows, open loop K = %d)\n", model->plant().c_str(), o.model.c_str(), o.data.c_str(),
              result["held_out"].get<bool>() ? "held-out" : "all", result["open_loop_k"].get<int>());
  std::printf("%-10s %14s %14s %14s\n", "quantity", "one-step rmse", "open-loop rmse", "rmse at K");
  for (const auto& [name, q] : result["quantities"].items()) {
    std::printf("%-10s %14.6g %14.6g %14.6g\n", name.c_str(), q["one_step_rmse"].get<double>(),
                q["open_loop_rmse"].get<double>(), q["open_loop_rmse_at_k"].get<double>());
  }
}

const Registrar kRegistrar{"model", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("model", "Train and evaluate neural world models, or write the cart-pole's equations as one");
  cmd->require_subcommand(1);

  auto t = std::make_shared<TrainOptions>();
  auto* train = cmd->add_subcommand("train", "Learn a world model from a data set (progress on stderr)");
  train->add_option("--plant", t->plant, "cartpole, ib or mountaincar")->required();
  train->add_option("--data", t->data, "Data set CSV (fuzzyrl dataset)")->required();
  train->add_option("--out", t->out, "Model file to write (JSON)")->required();
  train->add_option("--seed", t->seed, "Seed of the split, initialisation and minibatches");
  train->add_option("--epochs", t->epochs, "Maximum epochs per network (default: the plant's budget)");
  train->add_option("--threads", t->threads, "Networks trained in parallel (0 = all cores)");
  train->add_option("--hidden", t->hidden, "Hidden layer widths, e.g. 32,32 (default: the plant's, cart-pole 32,32, IB 64,64)");
  train->add_option("--cartpole-networks", t->cartpole_nets,
                    "Cart-pole state-change networks: joint (default, one network with 4 outputs) or separate (the paper's 4)");
  train->add_option("--cartpole-reward", t->cartpole_reward,
                    "Cart-pole model's reward: exact (default: the goal test on the predicted state), goal_gated, or "
                    "goal_network (the paper's: the learned goal probability; exploitable, docs/RESULTS.md)")
      ->capture_default_str();
  train->add_option("--support-margin", t->support_margin,
                    "Cart-pole: a state this share of the data's range beyond it ends the rollout (absorbed); < 0: no "
                    "support box (the paper's model)")
      ->capture_default_str();
  train->add_flag("--json", t->json, "Print one JSON object (the training record)");
  train->callback([t] { run_train(*t); });

  auto q = std::make_shared<EquationsOptions>();
  auto* equations = cmd->add_subcommand(
      "equations", "Write the cart-pole's own equations of motion as a model file: --model then scores on the true "
                   "dynamics at the model engine's speed");
  equations->add_option("--plant", q->plant, "cartpole (the one plant with equations here)")->capture_default_str();
  equations->add_option("--out", q->out, "Model file to write (JSON)")->required();
  equations->add_option("--substeps", q->substeps, "RK4 steps per control period (the plant's: 10)")->capture_default_str();
  equations->add_flag("--json", q->json, "Print one JSON object");
  equations->callback([q] { run_equations(*q); });

  auto e = std::make_shared<EvalOptions>();
  auto* eval = cmd->add_subcommand("eval", "One-step and open-loop errors of a model on a data set");
  eval->add_option("--model", e->model, "Model file (JSON)")->required();
  eval->add_option("--data", e->data, "Data set CSV")->required();
  eval->add_option("--horizon", e->horizon, "Open-loop steps K (default 50 cart-pole, 100 IB)");
  eval->add_flag("--json", e->json, "Print one JSON object");
  eval->callback([e] { run_eval(*e); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
