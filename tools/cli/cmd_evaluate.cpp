// `fuzzyrl evaluate`: the fitness F of one policy file, on a world model or the real plant.
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/registry.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/fitness_options.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/fitness/state_set.hpp"

namespace fuzzyrl::cli {
namespace {

struct Options {
  trainer::FitnessSetup setup = [] {
    trainer::FitnessSetup s;
    s.states = trainer::StateSet::kTest;
    return s;
  }();
  std::string policy;
  std::string per_state;
  bool json = false;
};

// One CSV row per start state: where it started (a plant that draws its own start
// states, e.g. the cart-pole) and how its rollout went (held: a goal plant's success),
// so a user can see which starts a policy fails from.
void write_per_state(std::ofstream& out, const Options& o, const trainer::ResolvedSetup& res,
                     const trainer::FitnessEngine& engine) {
  const plants::PlantInfo& info = plants::plant_info(o.setup.plant);
  const bool own_starts = info.evaluation_starts == plants::StartStates::kPlantReset;
  const std::vector<double> starts =
      own_starts ? trainer::reset_start_states(o.setup.plant, res.n_states, o.setup.seed, o.setup.states == trainer::StateSet::kTest)
                 : std::vector<double>{};
  const std::vector<std::string> names =
      own_starts ? plants::shared_plant(o.setup.plant).full_state_names() : std::vector<std::string>{};
  out << "state";
  for (const std::string& name : names) out << ',' << name;
  out << ",return" << (info.has_goal ? ",held\n" : "\n");
  out.precision(10);
  for (int s = 0; s < res.n_states; ++s) {
    const auto i = static_cast<std::size_t>(s);
    out << s;
    for (std::size_t k = 0; k < names.size(); ++k) out << ',' << starts[i * names.size() + k];
    out << ',' << engine.rollout_returns()[i];
    if (info.has_goal) out << ',' << static_cast<int>(engine.rollout_success()[i]);
    out << '\n';
  }
  if (!out) throw UserError("--per-state: writing '" + o.per_state + "' failed");
}

void run(Options o) {
  const policy::PlantSpec* spec = policy::find_plant_spec(o.setup.plant);
  if (spec == nullptr) throw UserError("--plant: '" + o.setup.plant + "' is not one of " + plants::known_plant_names());
  const bool from_data_rows = plants::plant_info(o.setup.plant).evaluation_starts == plants::StartStates::kDatasetRows;
  if (o.setup.real == !o.setup.model_path.empty()) throw UserError("give exactly one of --model MODEL.json and --real");
  if (from_data_rows && o.setup.data_path.empty() && o.setup.ib_starts != trainer::IbStarts::kLive) {
    throw UserError("--data: the IB draws its start states from a data set (or give --ib-starts live)");
  }
  policy::CompiledPolicy compiled;
  try {
    const policy::Policy pol = policy::read_policy_file(o.policy);
    if (pol.plant != o.setup.plant) throw UserError(o.policy + ": policy is for plant '" + pol.plant + "', not '" + o.setup.plant + "'");
    compiled = policy::CompiledPolicy::compile(pol, *spec);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
  // Opened before the rollouts, so a bad path fails before the work.
  std::ofstream per_state;
  if (!o.per_state.empty()) {
    per_state.open(o.per_state);
    if (!per_state) throw UserError("--per-state: cannot write '" + o.per_state + "'");
  }
  std::unique_ptr<trainer::FitnessEngine> engine;
  try {
    engine = trainer::make_fitness_engine(o.setup);
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
  const policy::CompiledPolicy* p = &compiled;
  trainer::FitnessResult r;
  engine->evaluate(std::span<const policy::CompiledPolicy* const>(&p, 1), std::span<trainer::FitnessResult>(&r, 1));
  const trainer::ResolvedSetup res = trainer::resolve(o.setup);
  trainer::FitnessSetup scored = o.setup;  // the states as scored (a data set may hold fewer)
  scored.n_states = res.n_states;
  if (!o.per_state.empty()) write_per_state(per_state, o, res, *engine);
  if (o.json) {
    nlohmann::json j{{"fitness", r.fitness},  {"penalty", -r.fitness}, {"success_rate", r.success_rate},
                     {"states", res.n_states}, {"set", trainer::state_set_name(o.setup.states)}, {"horizon", res.horizon},
                     {"gamma", res.gamma},     {"source", o.setup.real ? "real" : "model"},
                     {"state_set", trainer::state_set_json(scored)}};
    if (from_data_rows) j["ib_starts"] = trainer::ib_starts_name(o.setup.ib_starts);
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s on %s, %s, T = %d, gamma = %g: F = %.6g, penalty %.6g, success %.1f%%\n", o.policy.c_str(),
                o.setup.real ? "the real plant" : o.setup.model_path.c_str(), trainer::state_set_text(scored).c_str(),
                res.horizon, res.gamma, r.fitness, -r.fitness, 100.0 * r.success_rate);
  }
}

const Registrar kRegistrar{"evaluate", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("evaluate", "Fitness F of a policy on a world model (F~) or the real plant (F)");
  auto o = std::make_shared<Options>();
  cmd->add_option("--plant", o->setup.plant, "cartpole, ib or mountaincar")->required();
  cmd->add_option("--policy", o->policy, "Policy file (JSON)")->required();
  cmd->add_option("--model", o->setup.model_path, "World model file: rollouts through the model");
  cmd->add_flag("--real", o->setup.real, "Rollouts through the real plant library");
  add_enum_option(cmd, "--states", o->setup.states, trainer::parse_state_set, trainer::state_set_name,
                  "Start-state set: test (default: the states of fpsrl's and fgprl's real_fitness) or train (the "
                  "states their search scores on)");
  add_fitness_setup_options(cmd, o->setup);
  cmd->add_option("--per-state", o->per_state,
                  "Write one CSV row per start state (cart-pole: its theta, theta_dot, rho, rho_dot; the "
                  "rollout's discounted return; held = ended in the goal)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
