#include "trainer/node/trainer_node.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "idl/dds_endpoints.hpp"
#include "plants/dataset/dataset.hpp"
#include "plants/plant.hpp"
#include "plants/registry.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "trainer/distributed/distributed_engine.hpp"
#include "trainer/fgprl/fgprl.hpp"
#include "trainer/fgprl/tree.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/fitness/state_set.hpp"
#include "trainer/fpsrl/encoding.hpp"
#include "trainer/fpsrl/fpsrl.hpp"
#include "trainer/model/world_model.hpp"
#include "trainer/node/deployment.hpp"
#include "trainer/node/exploration.hpp"
#include "trainer/node/live_link.hpp"
#include "trainer/node/live_tracker.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};

// FPSRL's layout: a plant without a window (the cart-pole) `rules` rules over all its
// inputs; the IB one rule base per action over the first `top` (0 = all) features of
// its list in `features_path`.
PolicyLayout node_fpsrl_layout(const TrainerNodeConfig& cfg, const policy::PlantSpec& spec, bool mirrored) {
  if (plants::plant_info(cfg.plant).history == 1) return full_layout(spec, static_cast<std::size_t>(cfg.rules), mirrored);
  FeatureLists lists;
  try {
    lists = read_feature_lists(cfg.features_path);
  } catch (const std::exception& e) {
    throw std::invalid_argument("features '" + cfg.features_path + "': " + e.what());
  }
  if (lists.plant != spec.name) throw std::invalid_argument("features '" + cfg.features_path + "' is for plant '" + lists.plant + "'");
  if (lists.per_action.size() != spec.actions.size()) {
    throw std::invalid_argument("features '" + cfg.features_path + "': " + std::to_string(lists.per_action.size()) +
                                " lists for " + std::to_string(spec.actions.size()) + " actions");
  }
  PolicyLayout layout{spec.name, {}};
  for (std::size_t a = 0; a < spec.actions.size(); ++a) {
    auto list = lists.per_action[a];
    if (cfg.top > 0) {
      if (list.size() < static_cast<std::size_t>(cfg.top)) {
        throw std::invalid_argument("top " + std::to_string(cfg.top) + ": the list of " + spec.actions[a].name + " in '" +
                                    cfg.features_path + "' has only " + std::to_string(list.size()) + " features");
      }
      list.resize(static_cast<std::size_t>(cfg.top));
    }
    layout.bases.push_back(RuleBaseLayout{spec.actions[a].name, list, static_cast<std::size_t>(cfg.rules), false});
  }
  return layout;
}

void check_config(const TrainerNodeConfig& c) {
  const plants::PlantInfo* info = plants::find_plant_info(c.plant);
  if (info == nullptr) {
    throw std::invalid_argument("plant must be one of " + plants::known_plant_names() + ", got '" + c.plant + "'");
  }
  if (c.method != "fpsrl" && c.method != "fgprl") {
    throw std::invalid_argument("method must be fpsrl or fgprl, got '" + c.method + "'");
  }
  (void)parse_optimizer(c.optimizer);  // std::invalid_argument naming the unknown one
  if (c.data_path.empty() == !(c.record_seconds > 0)) {
    throw std::invalid_argument("give exactly one of data (a data set file) and record (seconds > 0)");
  }
  if (!c.publish && c.record_seconds > 0) throw std::invalid_argument("record needs DDS (publish must be on)");
  if (c.run_dir.empty()) throw std::invalid_argument("run_dir: name the run folder");
  if (c.aggregate_every < 0) throw std::invalid_argument("aggregate_every must be >= 0 (0: no data aggregation)");
  if (c.aggregate_every > 0 && !(c.record_seconds > 0)) {
    throw std::invalid_argument("aggregate_every needs record (it adds what the deployed versions ran to the recorded data)");
  }
  if (c.live_episodes < 0) throw std::invalid_argument("live_episodes must be >= 0 (0: no live selection)");
  if (!(c.live_margin >= 0)) throw std::invalid_argument("live_margin must be >= 0");
  if (!(c.live_wait_s >= 0)) throw std::invalid_argument("live_wait must be >= 0 seconds");
  if (!(c.failure_penalty >= 0) || !std::isfinite(c.failure_penalty)) {
    throw std::invalid_argument("failure_penalty must be >= 0, got " + num(c.failure_penalty));
  }
  if (c.failure_penalty > 0 && !info->has_goal) {
    throw std::invalid_argument("failure_penalty: plant '" + c.plant + "' has no goal to end in");
  }
  if (!(c.goal_shaping >= 0) || !std::isfinite(c.goal_shaping)) {
    throw std::invalid_argument("goal_shaping must be >= 0, got " + num(c.goal_shaping));
  }
  if (c.goal_shaping > 0 && !info->pole_tip) {
    throw std::invalid_argument("goal_shaping: plant '" + c.plant + "' has no pole tip to raise");
  }
  if (c.shadow_first) dds::check_shadow_criteria(c.shadow);
  if (c.until_live_success < 0) throw std::invalid_argument("until_live_success must be >= 0 (0: the planned rounds only)");
  if (c.until_live_success > 0) {
    if (!info->has_goal) throw std::invalid_argument("until_live_success: plant '" + c.plant + "' has no goal to hold");
    if (!(c.record_seconds > 0)) throw std::invalid_argument("until_live_success needs record (it watches the live episodes over DDS)");
    if (!(c.search_seconds > 0)) throw std::invalid_argument("until_live_success needs search_seconds > 0 (the bound of the extra rounds)");
  }
  if (c.exploration != "uniform" && c.exploration != "lattice") {
    throw std::invalid_argument("exploration must be uniform or lattice, got '" + c.exploration + "'");
  }
  if (!info->observation_is_state && c.record_seconds > 0) {
    throw std::invalid_argument("plant '" + c.plant + "': record is not possible (its data must hold the full latent state, "
                                "which the observation topic does not carry); give data (`fuzzyrl dataset --plant " + c.plant + "`)");
  }
  if (info->history > 1 && c.method == "fpsrl" && c.features_path.empty()) {
    throw std::invalid_argument("plant '" + c.plant + "' with method fpsrl needs features (a feature lists file from "
                                "`fuzzyrl select-features --out`), or use method fgprl");
  }
  if (c.top < 0) throw std::invalid_argument("top must be >= 0");
  if (c.method == "fgprl") {
    if (c.population < 2) throw std::invalid_argument("population must be >= 2");
    if (c.generations < 1) throw std::invalid_argument("generations must be >= 1");
    if (c.tune_particles < 2 && c.tune_iterations > 0) throw std::invalid_argument("tune_particles must be >= 2");
    if (c.tune_iterations < 0) throw std::invalid_argument("tune_iterations must be >= 0");
    if (c.max_rules < 1 || c.max_rules > 16) throw std::invalid_argument("max_rules must be in 1..16");
  }
  if (!(c.margin >= 0) || !std::isfinite(c.margin)) throw std::invalid_argument("margin must be >= 0, got " + num(c.margin));
  if (c.rules < 1 || c.rules > 64) throw std::invalid_argument("rules must be in 1..64");
  if (c.particles < 2) throw std::invalid_argument("particles must be >= 2");
  if (c.rounds < 1) throw std::invalid_argument("rounds must be >= 1");
  if (c.iterations < 1) throw std::invalid_argument("iterations must be >= 1");
  parse_topology(c.topology);  // throws std::invalid_argument naming it
  if (c.n_states < 1) throw std::invalid_argument("n_states must be >= 1");
  if (c.lineages < 1) throw std::invalid_argument("lineages must be >= 1");
  if (c.best_lineage_after < 0) throw std::invalid_argument("best_lineage_after must be >= 0 (0: lineages take turns throughout)");
  if (c.best_lineage_after > 0 && c.lineages < 2) {
    throw std::invalid_argument("best_lineage_after needs lineages >= 2 (it picks the best of them)");
  }
  if (c.fresh_extra_swarm && (c.until_live_success <= 0 || c.method != "fpsrl")) {
    throw std::invalid_argument("fresh_extra_swarm needs method fpsrl and until_live_success (it is the extra rounds' swarm)");
  }
  check_ib_starts(c.ib_starts);
  if (!(c.ib_setpoint >= 0 && c.ib_setpoint <= 100)) throw std::invalid_argument("ib_setpoint must be in [0, 100]");
  if (!(c.gamma >= 0 && c.gamma <= 1)) throw std::invalid_argument("gamma must be in [0, 1] (0: the paper's)");
  if (c.domain < 0 || c.domain > 232) throw std::invalid_argument("domain must be in 0..232, got " + std::to_string(c.domain));
}

}  // namespace

void request_trainer_stop() { g_stop.store(true); }

nlohmann::json run_trainer(const TrainerNodeConfig& cfg, const TrainerLog& log) {
  check_config(cfg);
  g_stop.store(false);
  RunFiles run(cfg.run_dir, log);
  const auto plant = plants::make_plant(cfg.plant);
  const policy::PlantSpec& spec = *policy::find_plant_spec(cfg.plant);
  if (cfg.method == "fpsrl") (void)node_fpsrl_layout(cfg, spec, false);  // a bad features file fails now, not after training
  nlohmann::json summary{{"plant", cfg.plant}, {"method", cfg.method}, {"optimizer", cfg.optimizer}, {"seed", cfg.seed},
                         {"run_dir", cfg.run_dir}, {"margin", cfg.margin}};
  run.say("trainer: plant " + cfg.plant + ", method " + cfg.method + ", run dir " + cfg.run_dir + ", domain " +
          std::to_string(cfg.domain));

  Deployment deploy(cfg, spec, run, [] { return g_stop.load(); });
  deploy.discover();
  LiveLink* const link = deploy.link();  // null offline

  // ---- 1. data ----
  std::string data_path = run.path("data.csv").string();
  std::optional<std::uint64_t> explore_version;
  std::map<std::uint64_t, ObsRecord> all_obs;  // data aggregation: everything recorded
  std::map<std::uint64_t, ActRecord> all_acts;
  ObservationBox explore_box;
  if (cfg.record_seconds > 0) {
    policy::Policy explore = exploration_policy(cfg.plant, cfg.exploration, cfg.seed, 0);
    run.event("phase", {{"phase", "explore"}});
    // Recording starts before the swap so no transition of the new version is missed;
    // only actions tagged with the exploration version are kept.
    link->set_recording(true);
    const std::string outcome = deploy.publish(explore, {{"method", "exploration"}, {"seed", cfg.seed},
                                                  {"exploration", cfg.exploration},
                                                  {"note", exploration_note(cfg.exploration)}});
    if (outcome != "live") throw std::runtime_error("the exploration policy did not go live: " + outcome);
    explore_version = deploy.active()->version;
    run.say("trainer: recording " + num(cfg.record_seconds) + " s of exploration from the topics");
    run.event("phase", {{"phase", "record"}, {"seconds", cfg.record_seconds}});
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(cfg.record_seconds));
    auto last_report = Clock::now();
    while (Clock::now() < until && !g_stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (Clock::now() - last_report > std::chrono::seconds(5)) {
        last_report = Clock::now();
        run.event("recording", {{"observations", link->observations()}});
      }
    }
    link->set_recording(false);
    if (g_stop) throw std::runtime_error("stopped");
    std::map<std::uint64_t, ObsRecord> obs;
    std::map<std::uint64_t, ActRecord> acts;
    link->take(obs, acts);
    const auto [rows, trajs] = write_transitions(*plant, obs, acts, {*explore_version}, data_path);
    if (cfg.aggregate_every > 0) {
      // Data aggregation records on through the search; what the exploration saw so
      // far bounds the states of later rows.
      all_obs = std::move(obs);
      all_acts = std::move(acts);
      explore_box.assign(plant->observation_names().size(), {std::numeric_limits<double>::infinity(),
                                                             -std::numeric_limits<double>::infinity()});
      for (const auto& [seq, o] : all_obs) {
        for (std::size_t j = 0; j < explore_box.size() && j < o.values.size(); ++j) {
          explore_box[j].first = std::min(explore_box[j].first, o.values[j]);
          explore_box[j].second = std::max(explore_box[j].second, o.values[j]);
        }
      }
      link->set_recording(true);
    }
    run.say("trainer: recorded " + std::to_string(obs.size()) + " observations, " + std::to_string(acts.size()) +
            " actions -> " + std::to_string(rows) + " transitions in " + std::to_string(trajs) + " trajectories");
    run.event("recorded", {{"observations", obs.size()}, {"actions", acts.size()}, {"rows", rows}, {"trajectories", trajs}});
    summary["recorded"] = {{"observations", obs.size()}, {"actions", acts.size()}, {"rows", rows}, {"trajectories", trajs}};
  } else {
    std::error_code ec;
    fs::copy_file(cfg.data_path, data_path, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("data '" + cfg.data_path + "': cannot copy into the run folder: " + ec.message());
  }
  plants::Dataset data = plants::read_dataset(data_path);
  check_dataset(data, cfg.plant, data_path);
  summary["data"] = {{"path", data_path}, {"rows", data.rows}, {"source", cfg.data_path.empty() ? "recorded" : cfg.data_path}};

  // ---- 2. world model ----
  run.event("phase", {{"phase", "model"}});
  ModelTrainConfig mc = default_train_config(cfg.plant);
  mc.seed = cfg.seed;
  mc.threads = cfg.threads;
  if (cfg.model_epochs > 0) mc.net.max_epochs = cfg.model_epochs;
  if (cfg.model_patience > 0) mc.net.patience = cfg.model_patience;
  run.say("trainer: training the world model on " + std::to_string(data.rows) + " rows (max " +
          std::to_string(mc.net.max_epochs) + " epochs)");
  const double t_model = run.elapsed();
  std::shared_ptr<const WorldModel> model =
      train_world_model(data, data_path, mc, [&](const std::string& line) { run.say("trainer: model: " + line); });
  std::string model_path = run.path("model.json").string();
  save_world_model(*model, model_path);
  const nlohmann::json model_eval = evaluate_world_model(*model, data);
  run.event("model", {{"seconds", run.elapsed() - t_model}, {"path", model_path}});
  summary["model"] = {{"path", model_path}, {"seconds", run.elapsed() - t_model}, {"evaluation", model_eval}};
  if (g_stop) throw std::runtime_error("stopped");

  // ---- 3. search ----
  FitnessSetup fs_setup;
  fs_setup.plant = cfg.plant;
  fs_setup.n_states = cfg.n_states;
  fs_setup.horizon = cfg.horizon;
  fs_setup.gamma = cfg.gamma;
  fs_setup.seed = cfg.seed;
  fs_setup.threads = cfg.threads;
  fs_setup.failure_penalty = cfg.failure_penalty;
  fs_setup.goal_shaping = cfg.goal_shaping;
  const bool from_data_rows = plants::plant_info(cfg.plant).evaluation_starts == plants::StartStates::kDatasetRows;
  if (from_data_rows) {
    fs_setup.data_path = data_path;  // the IB's start states
    fs_setup.ib_starts = cfg.ib_starts;
    fs_setup.ib_setpoint = cfg.ib_setpoint;
  }
  // The search's fitness, over the ranks of an MPI job when there is one.
  auto engine = distributed::make_search_engine(fs_setup, model);
  std::uint64_t pruned_by_earlier_engines = 0;  // engines of the models retrained away
  distributed::RankStats ranks_of_earlier_engines;  // the same for their rank figures
  const ResolvedSetup resolved = resolve(fs_setup);
  const Optimizer optimizer = parse_optimizer(cfg.optimizer);
  auto model_fitness = [&](const policy::Policy& p) {
    const auto c = policy::CompiledPolicy::compile(p, spec);
    const policy::CompiledPolicy* ptr = &c;
    FitnessResult r;
    engine->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&r, 1));
    return r.fitness;
  };
  double active_fitness = -std::numeric_limits<double>::infinity();
  if (deploy.active()) {
    active_fitness = model_fitness(*deploy.active());
    run.say("trainer: active policy v" + std::to_string(deploy.active()->version) + " has model fitness " + num(active_fitness));
  }
  summary["active_model_fitness_at_start"] = std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr);

  std::ofstream curve(run.path("curve.csv"), std::ios::trunc);
  curve << "round,iteration,evaluations,seconds,best,mean\n";
  auto score = [&](std::span<const policy::CompiledPolicy* const> ps, std::span<double> f, bool with_floors) {
    std::vector<FitnessResult> r(ps.size());
    engine->evaluate(ps, r, with_floors ? std::vector<double>(f.begin(), f.end()) : std::vector<double>{});
    for (std::size_t i = 0; i < ps.size(); ++i) f[i] = r[i].fitness;
  };
  const PolicyBatchFitness batch = [&](std::span<const policy::CompiledPolicy* const> ps, std::span<double> f) {
    score(ps, f, false);
  };
  // FPSRL's swarm hands each particle's personal best in f on entry (pso.hpp): the
  // engine stops a rollout that can no longer beat it (exact, the swarm moves the same).
  const PolicyBatchFitness swarm_batch = [&](std::span<const policy::CompiledPolicy* const> ps, std::span<double> f) {
    score(ps, f, cfg.prune);
  };
  std::optional<policy::Policy> best;
  double best_fitness = -std::numeric_limits<double>::infinity();
  std::uint64_t evaluations = 0;
  // What every published search result records, whatever the method: the round, the
  // budget so far, data, model, fitness set-up and the policy it replaces.
  const nlohmann::json model_states = [&] {
    FitnessSetup scored = fs_setup;
    scored.n_states = resolved.n_states;
    return state_set_json(scored);
  }();
  auto search_provenance = [&](int round) {
    nlohmann::json fitness{{"n_states", resolved.n_states}, {"horizon", resolved.horizon}, {"gamma", resolved.gamma},
                           {"seed", cfg.seed}, {"states", "train"}};
    if (from_data_rows) fitness["ib_starts"] = cfg.ib_starts;
    if (from_data_rows && cfg.ib_starts == "live") fitness["ib_setpoint"] = cfg.ib_setpoint;
    if (cfg.failure_penalty > 0) fitness["failure_penalty"] = cfg.failure_penalty;
    if (cfg.goal_shaping > 0) fitness["goal_shaping"] = cfg.goal_shaping;
    return nlohmann::json{{"method", cfg.method}, {"optimizer", cfg.optimizer}, {"seed", cfg.seed}, {"round", round}, {"evaluations", evaluations},
                          {"model_fitness", best_fitness}, {"model_states", model_states}, {"data", data_path},
                          {"data_rows", data.rows},
                          {"data_fingerprint", std::to_string(dataset_fingerprint(data))}, {"model", model_path},
                          {"fitness", fitness},
                          {"previous_version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)},
                          {"previous_model_fitness", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}};
  };
  // Live selection (deployment.hpp): the model-fitness bar a new candidate must clear
  // stays where the last search result set it, so the search does not republish what
  // a reinstatement just replaced.
  auto reinstate_context = [&] {
    return nlohmann::json{{"evaluations", evaluations}, {"data", data_path}, {"model", model_path}};
  };
  // Data aggregation (beyond the paper): every `aggregate_every` rounds the transitions
  // recorded under the exploration and every searched version (inside the exploration's
  // observation box) become the data set, the world model is retrained on it, and the
  // best and the active policy are scored again on the new model.
  nlohmann::json aggregations = nlohmann::json::array();
  // FPSRL: each lineage's best so far (a round continues its lineage from there).
  // With fresh_extra_swarm the extra rounds are one more lineage, the last.
  const auto n_lineages = static_cast<std::size_t>(cfg.lineages + (cfg.fresh_extra_swarm ? 1 : 0));
  std::vector<std::optional<policy::Policy>> lineage_best(n_lineages);
  std::vector<double> lineage_fitness(n_lineages, -std::numeric_limits<double>::infinity());
  std::vector<SearchState> lineage_swarm(n_lineages);                  // each lineage's one swarm (or CMA-ES search)
  std::vector<std::vector<double>> lineage_position(n_lineages);       // its best, encoded
  int restarts = 0;
  auto maybe_aggregate = [&](int round) {
    if (!link || cfg.aggregate_every <= 0 || !explore_version || (round + 1) % cfg.aggregate_every != 0 || g_stop) return;
    std::map<std::uint64_t, ObsRecord> obs;
    std::map<std::uint64_t, ActRecord> acts;
    link->take(obs, acts);
    all_obs.merge(obs);
    all_acts.merge(acts);
    std::set<std::uint64_t> versions{*explore_version};
    for (const auto& [version, origin] : deploy.lineage()) versions.insert(version);
    const std::string path = run.path("data_r" + std::to_string(round + 1) + ".csv").string();
    const auto [rows, trajs] = write_transitions(*plant, all_obs, all_acts, versions, path, &explore_box);
    plants::Dataset aggregated = plants::read_dataset(path);
    check_dataset(aggregated, cfg.plant, path);
    const double t0 = run.elapsed();
    std::shared_ptr<const WorldModel> retrained =
        train_world_model(aggregated, path, mc, [&](const std::string& line) { run.say("trainer: model: " + line); });
    const std::string retrained_path = run.path("model_r" + std::to_string(round + 1) + ".json").string();
    save_world_model(*retrained, retrained_path);
    data = std::move(aggregated);
    data_path = path;
    model = std::move(retrained);
    model_path = retrained_path;
    pruned_by_earlier_engines += engine->pruned_evaluations();
    ranks_of_earlier_engines += engine->rank_stats();
    engine.reset();  // its workers' engines go before the new ones come
    engine = distributed::make_search_engine(fs_setup, model);
    const double old_best = best_fitness;
    if (cfg.method == "fpsrl") {
      // The best is one of the lineages' bests; on the new model another may lead.
      best_fitness = -std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < lineage_best.size(); ++l) {
        lineage_swarm[l].rescore();  // its personal bests were scored on the old model
        if (!lineage_best[l]) continue;
        lineage_fitness[l] = model_fitness(*lineage_best[l]);
        if (lineage_fitness[l] > best_fitness) {
          best_fitness = lineage_fitness[l];
          best = lineage_best[l];
        }
      }
    } else if (best) {
      best_fitness = model_fitness(*best);
    }
    if (deploy.active() && !deploy.is_exploration(deploy.active()->version)) active_fitness = model_fitness(*deploy.active());
    aggregations.push_back({{"round", round + 1}, {"rows", rows}, {"trajectories", trajs}, {"data", path},
                            {"model", model_path}, {"model_seconds", run.elapsed() - t0},
                            {"best_model_fitness_before", old_best}, {"best_model_fitness_after", best_fitness},
                            {"active_model_fitness_after", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}});
    run.event("aggregated", aggregations.back());
    run.say("trainer: aggregated " + std::to_string(rows) + " transitions (exploration and deployed versions), model "
            "retrained in " + num(run.elapsed() - t0) + " s; best F~ " + num(old_best) + " -> " + num(best_fitness));
  };
  const double t_search = run.elapsed();
  int rounds_done = 0;
  // Whether to run round `round` (0-based): the planned rounds, then, with
  // until_live_success, more while the active version has not held the goal in its
  // newest live episodes. Within search_seconds either way.
  auto live_goal_streak = [&]() { return deploy.active_live().value_or(LiveTracker::Stats{}).success_streak; };
  auto another_round = [&](int round) {
    if (g_stop) return false;
    if (cfg.search_seconds > 0 && run.elapsed() - t_search >= cfg.search_seconds) return false;
    if (round < cfg.rounds) return true;
    if (cfg.until_live_success <= 0) return false;
    if (live_goal_streak() >= cfg.until_live_success) return false;
    if (round == cfg.rounds) {
      run.event("phase", {{"phase", "search_until_live_success"}, {"episodes", cfg.until_live_success},
                          {"version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)}});
      run.say("trainer: the planned rounds are done; searching on until the active version holds the goal in " +
              std::to_string(cfg.until_live_success) + " live episodes in a row (at most " +
              num(cfg.search_seconds) + " s of search in all)");
    }
    return true;
  };
  // In the extra rounds a version on a live streak is left to run: only one whose
  // newest complete episode did not hold the goal is replaced. Otherwise every data
  // aggregation, which rescores the best and the active on a new model, would swap in a
  // new version before the old one had run its N episodes (seen in a full demo: 18
  // versions, none with 5 episodes).
  auto may_replace_active = [&](int round) {
    if (round < cfg.rounds) return true;
    const std::optional<LiveTracker::Stats> live = deploy.active_live();
    return !live || (live->episodes > 0 && live->success_streak == 0);
  };
  // Which lineage a round continues: the extra rounds' own (fresh_extra_swarm), in
  // turn, or in the tournament's second part the best so far (the first on a tie).
  auto lineage_of_round = [&](int round) {
    if (cfg.fresh_extra_swarm && round >= cfg.rounds) return static_cast<std::size_t>(cfg.lineages);
    if (cfg.best_lineage_after == 0 || round < cfg.best_lineage_after) return static_cast<std::size_t>(round % cfg.lineages);
    const auto planned_end = lineage_fitness.begin() + cfg.lineages;
    return static_cast<std::size_t>(std::max_element(lineage_fitness.begin(), planned_end) - lineage_fitness.begin());
  };
  auto round_label = [&](int round) {
    // Appended piece by piece: GCC 12 reports `"/" + std::string` inlined here as an
    // overlapping memcpy (-Wrestrict, GCC bug 105329).
    std::string label = std::to_string(round + 1);
    if (round < cfg.rounds) {
      label += '/';
      label += std::to_string(cfg.rounds);
    } else {
      label += " (extra)";
    }
    return label;
  };
  nlohmann::json front_points = nlohmann::json::array();  // every member of the final front (fgprl)
  if (cfg.method == "fpsrl") {
    // Mirrored pairs halve the search space (the cart-pole's odd symmetry); an odd
    // rule count cannot be mirrored and runs the paper's plain layout.
    const bool mirrored = plants::plant_info(cfg.plant).mirror_symmetric && cfg.mirror && cfg.rules % 2 == 0;
    const FlatEncoding encoding(spec, node_fpsrl_layout(cfg, spec, mirrored), observed_input_ranges(data, spec));
    run.event("phase", {{"phase", "search"}, {"dimension", encoding.dimension()}, {"complexity", encoding.complexity()}});
    run.say("trainer: FPSRL, " + std::to_string(cfg.rules) + (mirrored ? " mirrored" : "") + " rules (complexity " + std::to_string(encoding.complexity()) +
            ", " + std::to_string(encoding.dimension()) + " parameters), " + std::to_string(cfg.particles) +
            " particles, " + std::to_string(cfg.rounds) + " rounds of " + std::to_string(cfg.iterations) + " iterations" +
            (cfg.lineages > 1 ? " in " + std::to_string(cfg.lineages) + " lineages" : std::string()) + "; F~ over " + std::to_string(resolved.n_states) + " start states, horizon " +
            std::to_string(resolved.horizon) + ", gamma " + num(resolved.gamma));
    for (int round = 0; another_round(round); ++round) {
      const std::size_t lin = lineage_of_round(round);
      OptimizerConfig search;
      search.kind = optimizer;
      PsoConfig& pso = search.pso;
      pso.particles = static_cast<std::size_t>(cfg.particles);
      pso.max_iterations = static_cast<std::size_t>(cfg.iterations);
      if (optimizer == Optimizer::kCmaes) {
        // The swarm's budget per round, in CMA-ES generations of its own population.
        pso.max_iterations = 0;
        pso.max_evaluations = static_cast<std::uint64_t>(cfg.particles) * static_cast<std::uint64_t>(cfg.iterations);
      }
      pso.topology = parse_topology(cfg.topology);
      pso.seed = child_seed(cfg.seed, SeedStream::kPsoRound, static_cast<std::uint64_t>(round));
      if (cfg.search_seconds > 0) pso.max_seconds = std::max(1.0, cfg.search_seconds - (run.elapsed() - t_search));
      // The lineage's swarm goes on where its last round stopped (its first round
      // starts a fresh swarm from this round's seed).
      // A restarted lineage (restart_stalled) starts its fresh swarm from its best.
      const bool restart = lineage_swarm[lin].empty() && !lineage_position[lin].empty();
      const double before = lineage_fitness[lin];
      const FpsrlResult r = run_fpsrl(encoding, spec, swarm_batch, search,
                                      restart ? std::span<const double>(lineage_position[lin]) : std::span<const double>(),
                                      &lineage_swarm[lin]);
      for (const auto& pt : r.search.curve) {
        curve << round << "," << pt.iteration << "," << (evaluations + pt.evaluations) << ","
              << num(t_search + pt.seconds) << "," << num(std::max(pt.best, best_fitness)) << "," << num(pt.mean) << "\n";
      }
      curve.flush();
      evaluations += r.search.evaluations;
      ++rounds_done;
      if (r.fitness > lineage_fitness[lin]) {
        lineage_fitness[lin] = r.fitness;
        lineage_best[lin] = r.policy;
        lineage_position[lin] = r.search.best_position;
      }
      if (r.fitness > best_fitness) {
        best_fitness = r.fitness;
        best = r.policy;
      }
      run.event("search", {{"round", round}, {"lineage", lin}, {"round_model_fitness", r.fitness}, {"restarted", restart},
                           {"evaluations", evaluations}, {"best_model_fitness", best_fitness},
                           {"active_model_fitness", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}});
      run.say("trainer: round " + round_label(round) +
              (cfg.lineages > 1 ? " (lineage " + std::to_string(lin + 1) + ", F~ " + num(r.fitness) + ")" : std::string()) + ": " +
              std::to_string(evaluations) + " evaluations, best F~ " + num(best_fitness) + ", active F~ " +
              (std::isfinite(active_fitness) ? num(active_fitness) : std::string("none")));
      const bool stalled = std::isfinite(before) && !(r.fitness - before > 1e-3 * std::abs(before));
      if (cfg.restart_stalled && stalled) {
        lineage_swarm[lin] = SearchState{};  // its next round starts afresh from its best
        ++restarts;
        run.say("trainer: lineage " + std::to_string(lin + 1) + " stalled (F~ " + num(before) + " -> " + num(r.fitness) +
                "): its next round starts a fresh swarm from its best");
      }
      if (best && best_fitness > active_fitness + cfg.margin && may_replace_active(round)) deploy.await_live_episodes();
      deploy.maybe_reinstate(reinstate_context());
      maybe_aggregate(round);
      if (best && best_fitness > active_fitness + cfg.margin && may_replace_active(round)) {
        nlohmann::json prov = search_provenance(round);
        prov.update({{"rules", cfg.rules}, {"mirrored", mirrored}, {"particles", cfg.particles}, {"complexity", encoding.complexity()},
                     {"lineages", cfg.lineages}, {"best_lineage_after", cfg.best_lineage_after},
                     {"fresh_extra_swarm", cfg.fresh_extra_swarm},
                     {"restart_stalled", cfg.restart_stalled}});
        const std::string outcome = deploy.publish(*best, prov);
        if (outcome == "live" || !link) active_fitness = best_fitness;
      }
    }

  } else {
    // FGPRL: the GP has no per-generation hook (fgprl.hpp), so the node runs it in
    // rounds of independent runs (seed per round) and merges their tuned fronts.
    const fgprl::FloatBounds bounds(spec, observed_input_ranges(data, spec));
    fgprl::FgprlConfig gp;
    gp.population = static_cast<std::size_t>(cfg.population);
    gp.generations = static_cast<std::size_t>(cfg.generations);
    gp.limits.max_rules = static_cast<std::size_t>(cfg.max_rules);
    // Room for every rule base at the rule and dimension limits (as `fuzzyrl fgprl`).
    gp.limits.max_nodes = 1 + spec.actions.size() * (2 + gp.limits.max_rules * (2 + 4 * gp.limits.max_dims));
    gp.tune_particles = static_cast<std::size_t>(std::max(cfg.tune_particles, 2));
    gp.tune_iterations = static_cast<std::size_t>(cfg.tune_iterations);
    gp.tune_optimizer = optimizer;
    fgprl::check_config(gp, spec.actions.size());  // std::invalid_argument naming the field
    run.event("phase", {{"phase", "search"}, {"method", "fgprl"}, {"population", cfg.population}, {"generations", cfg.generations}});
    run.say("trainer: FGPRL, population " + std::to_string(cfg.population) + " x " + std::to_string(cfg.generations) +
            " generations per round, " + std::to_string(cfg.rounds) + " rounds, max " + std::to_string(cfg.max_rules) +
            " rules, tuning " + std::to_string(gp.tune_particles) + " x " + std::to_string(gp.tune_iterations) +
            " per front member; F~ over " + std::to_string(resolved.n_states) +
            (from_data_rows ? " start states (" + cfg.ib_starts + ")" : std::string(" start states")) +
            ", horizon " + std::to_string(resolved.horizon) + ", gamma " + num(resolved.gamma));
    fgprl::ParetoArchive archive;
    int best_complexity = 0;  // of the front member `best` was made from
    struct PublishedPoint {
      int complexity;
      double fitness;
      std::uint64_t version;
    };
    std::vector<PublishedPoint> published_points;
    for (int round = 0; another_round(round); ++round) {
      gp.seed = child_seed(cfg.seed, SeedStream::kGpRound, static_cast<std::uint64_t>(round));
      const double t_round = run.elapsed();
      const fgprl::FgprlResult r = fgprl::run_fgprl(spec, bounds, batch, gp);
      for (const auto& g : r.curve) {
        curve << round << "," << g.generation << "," << (evaluations + g.evaluations) << "," << num(t_round + g.seconds)
              << "," << num(std::max({g.best_fitness, best_fitness, archive.best_fitness()})) << ",nan\n";
      }
      curve.flush();
      evaluations += r.evaluations + r.tune_evaluations;
      ++rounds_done;
      for (const auto& m : r.front) archive.offer(m.tree, m.complexity, m.fitness);
      for (const auto& m : r.tuned_front) archive.offer(m.tree, m.complexity, m.fitness);
      if (archive.size() == 0) continue;
      // Sorted by complexity with fitness strictly increasing: the last is the best.
      const fgprl::Member& top = archive.members().back();
      // A simpler tree of the same F~ displaces the best from the front: it is the better
      // policy to read and sign off, so it is published too (without the margin).
      const bool simpler = best && top.fitness == best_fitness && top.complexity < best_complexity;
      if (top.fitness > best_fitness || simpler) {
        best_fitness = top.fitness;
        best_complexity = top.complexity;
        best = fgprl::to_policy(top.tree, spec);
      }
      run.event("search", {{"round", round}, {"evaluations", evaluations}, {"best_model_fitness", best_fitness},
                           {"front_size", archive.size()},
                           {"active_model_fitness", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}});
      run.say("trainer: round " + round_label(round) + ": " +
              std::to_string(evaluations) + " evaluations, front of " + std::to_string(archive.size()) + ", best F~ " +
              num(best_fitness) + " (complexity " + std::to_string(top.complexity) + "), active F~ " +
              (std::isfinite(active_fitness) ? num(active_fitness) : std::string("none")));
      const bool replaces = best && (best_fitness > active_fitness + cfg.margin || (simpler && best_fitness >= active_fitness)) &&
                            may_replace_active(round);
      if (replaces) deploy.await_live_episodes();
      deploy.maybe_reinstate(reinstate_context());
      maybe_aggregate(round);
      if (replaces) {
        nlohmann::json prov = search_provenance(round);
        prov.update({{"population", cfg.population}, {"generations", cfg.generations}, {"max_rules", cfg.max_rules},
                     {"gp_seed", gp.seed}, {"tune", {{"particles", gp.tune_particles}, {"iterations", gp.tune_iterations}}},
                     {"front_size", archive.size()}, {"complexity", top.complexity}});
        const std::uint64_t version = deploy.next_version();
        const std::string outcome = deploy.publish(*best, prov);
        published_points.push_back({top.complexity, top.fitness, version});
        if (outcome == "live" || !link) active_fitness = best_fitness;
      }
    }
    for (const auto& m : archive.members()) {
      nlohmann::json version = nullptr;
      for (const auto& pp : published_points) {
        if (pp.complexity == m.complexity && pp.fitness == m.fitness) version = pp.version;
      }
      front_points.push_back({{"version", version}, {"complexity", m.complexity}, {"model_fitness", m.fitness}});
    }
    summary["front_size"] = archive.size();
  }
  curve.close();
  if (cfg.until_live_success > 0) {
    // The search time ran out while the active version was on a live streak: its
    // episodes go on without the search, so the streak is watched to its end (the goal,
    // or a failed episode) instead of being cut off mid-run (seen in a full demo: 3 held
    // in a row at the time bound, then 5 of 5 after). Nothing is searched or published
    // meanwhile. Bounded: at most N - streak more episodes, within live_wait_s.
    bool met_after_search_time = false;
    if (const int streak = live_goal_streak(); !g_stop && streak > 0 && streak < cfg.until_live_success) {
      run.event("phase", {{"phase", "finish_live_streak"}, {"version", deploy.active()->version}, {"streak", streak},
                          {"episodes", cfg.until_live_success}});
      run.say("trainer: search time is up with v" + std::to_string(deploy.active()->version) + " on a streak of " +
              std::to_string(streak) + " held episodes; watching it to the end of its streak (at most " +
              num(cfg.live_wait_s) + " s)");
      dds::wait_for(
          [&] {
            const int now = live_goal_streak();
            return g_stop || now == 0 || now >= cfg.until_live_success;  // a failed episode resets it to 0
          },
          std::chrono::duration<double>(cfg.live_wait_s));
      met_after_search_time = live_goal_streak() >= cfg.until_live_success;
    }
    const int streak = live_goal_streak();
    const bool met = streak >= cfg.until_live_success;
    const nlohmann::json live_goal{{"episodes", cfg.until_live_success}, {"met", met}, {"streak", streak},
                 {"version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)},
                 {"extra_rounds", std::max(0, rounds_done - cfg.rounds)},
                 {"met_after_search_time", met_after_search_time}};
    run.event("live_goal", live_goal);
    run.say(std::string("trainer: ") +
            (met ? "v" + std::to_string(deploy.active()->version) + " held the goal in its last " + std::to_string(streak) +
                       " live episodes"
                 : "the goal was not held in " + std::to_string(cfg.until_live_success) +
                       " live episodes in a row within the search time (active version's streak " +
                       std::to_string(streak) + ")") +
            " after " + std::to_string(rounds_done) + " rounds");
    summary["live_goal"] = live_goal;
  }

  // The last search result has had no live episodes yet: watch it (bounded), then
  // the same check once more.
  if (link && cfg.live_episodes > 0 && deploy.active() && !g_stop && !deploy.is_exploration(deploy.active()->version)) {
    const std::uint64_t watched = deploy.active()->version;
    run.event("phase", {{"phase", "live_check"}, {"version", watched}, {"episodes", cfg.live_episodes}});
    run.say("trainer: watching v" + std::to_string(watched) + " live for " + std::to_string(cfg.live_episodes) +
            " complete episodes (at most " + num(cfg.live_wait_s) + " s)");
    deploy.await_live_episodes();
    deploy.maybe_reinstate(reinstate_context());
  }
  if (link) {
    // By the version whose policy ran (a reinstated version counts under that one).
    nlohmann::json live = nlohmann::json::object();
    for (const auto& [origin, st] : deploy.live_by_policy()) {
      live[std::to_string(origin)] = {{"episodes", st.episodes}, {"mean_penalty", st.mean_penalty}};
    }
    summary["live"] = live;
    if (cfg.aggregate_every > 0) summary["aggregations"] = aggregations;
    summary["reinstated"] = deploy.reinstated();
  }

  // ---- 4. front and summary ----
  // Points {version, complexity, model_fitness}: FPSRL what was published; FGPRL
  // every member of the merged Pareto front (version null unless it was published).
  nlohmann::json front = nlohmann::json::array();
  if (cfg.method == "fgprl") {
    front = front_points;
  } else {
    for (const auto& p : deploy.published()) {
      if (p.contains("model_fitness")) front.push_back({{"version", p["version"]}, {"complexity", p["complexity"]}, {"model_fitness", p["model_fitness"]}});
    }
  }
  std::ofstream(run.path("front.json")) << nlohmann::json{{"format", "fuzzyrl.front"}, {"format_version", 1}, {"plant", cfg.plant}, {"method", cfg.method}, {"points", front}}.dump(2) << "\n";
  summary["published"] = deploy.published();
  summary["evaluations"] = evaluations;
  summary["pruned_evaluations"] = pruned_by_earlier_engines + engine->pruned_evaluations();
  distributed::RankStats ranks = ranks_of_earlier_engines;
  ranks += engine->rank_stats();
  ranks.add_to_summary(summary);
  summary["rounds"] = rounds_done;
  if (cfg.method == "fpsrl") summary["restarts"] = restarts;
  summary["search_seconds"] = run.elapsed() - t_search;
  summary["best_model_fitness"] = std::isfinite(best_fitness) ? nlohmann::json(best_fitness) : nlohmann::json(nullptr);
  summary["active_version"] = deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr);
  if (explore_version) summary["exploration_version"] = *explore_version;
  int swaps = 0;
  for (const auto& p : deploy.published()) swaps += (p["outcome"] == "live" && p["method"] != "exploration") ? 1 : 0;
  summary["swaps"] = swaps;
  summary["seconds"] = run.elapsed();
  summary["stopped"] = g_stop.load();
  std::ofstream(run.path("summary.json")) << summary.dump(2) << "\n";
  run.event("done", {{"swaps", swaps}, {"evaluations", evaluations}});
  run.say("trainer: done: " + std::to_string(deploy.published().size()) + " published, " + std::to_string(swaps) +
          " swaps, " + std::to_string(evaluations) + " evaluations");
  return summary;
}

}  // namespace fuzzyrl::trainer
