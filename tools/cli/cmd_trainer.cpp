// `fuzzyrl trainer run`: the trainer node (trainer/node/trainer_node.hpp) as a process:
// data from a file or recorded live over DDS under the exploration policy, world
// models, FPSRL or FGPRL, and hot swaps of better policies into the running controller.
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "idl/dds_participant.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/enum_option.hpp"
#include "tools/cli/runs.hpp"
#include "tools/cli/shadow_options.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::cli {
namespace {

struct TrainerOptions {
  trainer::TrainerNodeConfig config;
  int domain = -1;
  bool offline = false;
  bool json = false;
};

void on_signal(int) { trainer::request_trainer_stop(); }

const Registrar kRegistrar{"trainer", [](CLI::App& app) {
  auto* group = app.add_subcommand("trainer", "The trainer node: learn policies and hot-swap them into the controller");
  group->require_subcommand(1);
  auto* cmd = group->add_subcommand("run", "Record or load data, train world models, search policies, publish the better ones");
  auto o = std::make_shared<TrainerOptions>();
  auto& c = o->config;
  cmd->add_option("--plant", c.plant, "cartpole, ib or mountaincar (ib: --data only)")->capture_default_str();
  add_enum_option(cmd, "--method", c.search.method, trainer::parse_search_method, trainer::search_method_name,
                  "fpsrl or fgprl");
  cmd->add_option("--data", c.data.path, "data set CSV (as written by `fuzzyrl dataset`)");
  cmd->add_option("--record", c.data.record_seconds, "record this many seconds of exploration from the live topics");
  add_enum_option(cmd, "--exploration", c.data.exploration, trainer::parse_exploration, trainer::exploration_name,
                  "the recording's policy: uniform (uniformly random actions) or lattice (a fuzzy lattice of random levels)");
  cmd->add_option("--run-dir", c.run_dir,
                  "run folder: data, models, policies, log (default <runs root>/trainer-<plant>-<UTC stamp>; runs "
                  "root: FUZZYRL_RUNS or runs/)");
  cmd->add_option("--domain", o->domain, "DDS domain id (default: FUZZYRL_DOMAIN or 90)");
  cmd->add_option("--margin", c.deploy.margin, "publish when model fitness beats the active policy's by more than this")->capture_default_str();
  cmd->add_option("--seed", c.seed, "master seed")->capture_default_str();
  cmd->add_option("--rules", c.search.fpsrl.rules, "FPSRL rules")->capture_default_str();
  cmd->add_flag("--mirror,!--no-mirror", c.search.fpsrl.mirror,
                "rules in mirrored pairs (the cart-pole's odd symmetry; default on, needs an even --rules)");
  cmd->add_option("--features", c.search.fpsrl.features_path, "FPSRL on the IB: feature lists file (fuzzyrl select-features --out)");
  cmd->add_option("--top", c.search.fpsrl.top, "with --features: the first K features of each list (0: all)")->capture_default_str();
  cmd->add_option("--population", c.search.fgprl.population, "FGPRL individuals per generation")->capture_default_str();
  cmd->add_option("--generations", c.search.fgprl.generations, "FGPRL generations per round (generation 0 included)")->capture_default_str();
  cmd->add_option("--max-rules", c.search.fgprl.max_rules, "FGPRL rule slots per rule base")->capture_default_str();
  cmd->add_option("--tune-particles", c.search.fgprl.tune_particles, "FGPRL: PSO particles tuning each front member")->capture_default_str();
  cmd->add_option("--tune-iterations", c.search.fgprl.tune_iterations, "FGPRL: PSO iterations tuning each front member (0: none)")->capture_default_str();
  cmd->add_option("--particles", c.search.fpsrl.particles, "PSO particles")->capture_default_str();
  cmd->add_option("--rounds", c.search.rounds, "search rounds (a publish check after each; FGPRL: one GP run each)")->capture_default_str();
  cmd->add_option("--lineages", c.search.fpsrl.lineages,
                  "FPSRL: independent swarms taking the rounds in turn, each round continuing its own swarm "
                  "(1: one swarm through all rounds)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--best-lineage-after", c.search.fpsrl.best_lineage_after,
                  "FPSRL with --lineages > 1: after this many rounds in turn, every further round continues the lineage "
                  "with the best model fitness (0: the lineages take turns throughout)")
      ->capture_default_str();
  cmd->add_flag("--fresh-extra-swarm", c.search.fpsrl.fresh_extra_swarm,
                "FPSRL with --until-live-success: the extra rounds run a new swarm (fresh, its own seed) instead of "
                "continuing the planned rounds' swarm");
  cmd->add_flag("--restart-stalled", c.search.fpsrl.restart_stalled,
                "FPSRL: a lineage whose round improved its best by less than 0.1 % starts a fresh swarm from that best "
                "for its next round");
  cmd->add_flag("--prune,!--no-prune", c.search.fpsrl.prune,
                "FPSRL: stop a particle's model rollouts once they can no longer beat its personal best (exact: the "
                "same swarm, only faster; default on)");
  cmd->add_option("--iterations", c.search.fpsrl.iterations, "PSO iterations per round")->capture_default_str();
  add_enum_option(cmd, "--topology", c.search.fpsrl.topology, trainer::parse_topology, trainer::topology_name,
                  "PSO neighbourhood: ring or star");
  add_enum_option(cmd, "--optimizer", c.search.optimizer, trainer::parse_optimizer, trainer::optimizer_name,
                  "pso (the paper's particle swarm) or cmaes (CMA-ES with IPOP restarts, --particles x --iterations "
                  "evaluations per round): FPSRL's rounds and FGPRL's tuning");
  cmd->add_option("--search-seconds", c.search.seconds, "wall-time bound of the search (0: none)")->capture_default_str();
  cmd->add_option("--states", c.fitness.n_states, "start states of the model fitness")->capture_default_str();
  cmd->add_option("--horizon", c.fitness.horizon, "rollout horizon of the model fitness (0: paper's)")->capture_default_str();
  cmd->add_option("--gamma", c.fitness.gamma,
                  "discount of the model fitness (0: the paper's, cart-pole 0.994, IB 0.97; 1: the undiscounted return, "
                  "as a live episode's)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  add_enum_option(cmd, "--ib-starts", c.fitness.ib_starts, trainer::parse_ib_starts, trainer::ib_starts_name,
                  "IB start states of the model fitness: window (the paper's: rows with a full 30-step history), "
                  "reset (each trajectory's first row, the benchmark's reset state), mixed (half each) or live (the "
                  "benchmark's own reset at --ib-setpoint, where a live episode starts)");
  cmd->add_option("--ib-setpoint", c.fitness.ib_setpoint, "IB live starts: the live plant's setpoint p")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--failure-penalty", c.fitness.failure_penalty,
                  "cart-pole, beyond the paper: subtracted from the model fitness for every start state whose rollout "
                  "does not end in the goal (0: the paper's fitness)")
      ->capture_default_str();
  cmd->add_option("--goal-shaping", c.fitness.goal_shaping,
                  "cart-pole, beyond the paper: every step outside the goal also costs W x (1 - exp(-d^2/2)), d the "
                  "pole tip's distance from upright over the track's centre (0: the paper's fitness)")
      ->capture_default_str();
  cmd->add_option("--threads", c.threads, "fitness/model threads (0: all cores)")->capture_default_str();
  cmd->add_option("--model-epochs", c.model.epochs, "world model epochs (0: default)")->capture_default_str();
  cmd->add_option("--model-patience", c.model.patience, "world model early-stopping patience (0: default)")->capture_default_str();
  cmd->add_option("--aggregate-every", c.data.aggregate_every,
                  "with --record: every N rounds retrain the model on the exploration plus what the deployed versions "
                  "ran (data aggregation; 0: off)")
      ->capture_default_str();
  cmd->add_option("--live-episodes", c.live.episodes,
                  "live selection: complete episodes a version runs before it is judged against the best earlier "
                  "one, which is reinstated if better; the search deploys no new version before (0: off)")
      ->capture_default_str();
  cmd->add_option("--live-margin", c.live.margin,
                  "live selection: reinstate when the active version's mean live penalty exceeds the best's by this fraction")
      ->capture_default_str();
  cmd->add_option("--live-wait", c.live.wait_s, "live selection: seconds to wait for a version's live episodes (before the next deployment and after the search)")
      ->capture_default_str();
  cmd->add_option("--until-live-success", c.live.until_success,
                  "cart-pole with --record: after the planned rounds, search on (within --search-seconds, required) "
                  "until the active version swung up and held the pole in this many live episodes in a row (0: off)")
      ->capture_default_str();
  cmd->add_option("--discovery-timeout", c.dds.discovery_timeout_s, "seconds to wait for the controller")->capture_default_str();
  cmd->add_option("--confirm-timeout", c.dds.confirm_timeout_s, "seconds to wait for a version to go live")->capture_default_str();
  cmd->add_flag("--shadow,!--no-shadow", c.deploy.shadow_first,
                "run each candidate in the controller's shadow slot first and promote it only when it passes "
                "(the exploration policy and a first policy without an active one are published directly)")
      ->capture_default_str();
  add_shadow_criteria_options(cmd, c.deploy.shadow);
  cmd->add_flag("--offline", o->offline, "no DDS: train and write policies only (with --data)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object");
  cmd->callback([o] {
    auto cfg = o->config;
    cfg.dds.domain = o->domain >= 0 ? o->domain : dds::domain_from_env();
    cfg.dds.publish = !o->offline;
    if (cfg.run_dir.empty()) cfg.run_dir = default_run_dir("trainer", cfg.plant).string();
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    nlohmann::json summary;
    try {
      summary = trainer::run_trainer(cfg, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    } catch (const std::invalid_argument& e) {
      throw UserError(e.what());
    }
    if (o->json) {
      std::printf("%s\n", summary.dump().c_str());
    } else {
      std::printf("run folder: %s\n", cfg.run_dir.c_str());
      for (const auto& p : summary["published"]) {
        std::printf("version %s (%s): %s\n", p["version"].dump().c_str(), p["method"].get<std::string>().c_str(),
                    p["outcome"].get<std::string>().c_str());
      }
      std::printf("swaps %d, evaluations %s, best model fitness %s\n", summary["swaps"].get<int>(),
                  summary["evaluations"].dump().c_str(), summary["best_model_fitness"].dump().c_str());
    }
  });
}};

}  // namespace
}  // namespace fuzzyrl::cli
