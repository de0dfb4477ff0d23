#include "trainer/node/trainer_node.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "idl/dds_endpoints.hpp"
#include "plants/dataset/dataset.hpp"
#include "plants/plant.hpp"
#include "plants/registry.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/fitness/state_set.hpp"
#include "trainer/model/world_model.hpp"
#include "trainer/node/deployment.hpp"
#include "trainer/node/live_link.hpp"
#include "trainer/node/live_tracker.hpp"
#include "trainer/node/recording.hpp"
#include "trainer/node/round_search.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/node/search_model.hpp"
#include "trainer/optimizer/optimizer.hpp"

namespace fuzzyrl::trainer {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};

void check_config(const TrainerNodeConfig& c) {
  const plants::PlantInfo* info = plants::find_plant_info(c.plant);
  if (info == nullptr) {
    throw std::invalid_argument("plant must be one of " + plants::known_plant_names() + ", got '" + c.plant + "'");
  }
  if (c.data.path.empty() == !(c.data.record_seconds > 0)) {
    throw std::invalid_argument("give exactly one of data (a data set file) and record (seconds > 0)");
  }
  if (!c.dds.publish && c.data.record_seconds > 0) throw std::invalid_argument("record needs DDS (publish must be on)");
  if (c.run_dir.empty()) throw std::invalid_argument("run_dir: name the run folder");
  if (c.data.aggregate_every < 0) throw std::invalid_argument("aggregate_every must be >= 0 (0: no data aggregation)");
  if (c.data.aggregate_every > 0 && !(c.data.record_seconds > 0)) {
    throw std::invalid_argument("aggregate_every needs record (it adds what the deployed versions ran to the recorded data)");
  }
  if (c.live.episodes < 0) throw std::invalid_argument("live_episodes must be >= 0 (0: no live selection)");
  if (!(c.live.margin >= 0)) throw std::invalid_argument("live_margin must be >= 0");
  if (!(c.live.wait_s >= 0)) throw std::invalid_argument("live_wait must be >= 0 seconds");
  if (!(c.fitness.failure_penalty >= 0) || !std::isfinite(c.fitness.failure_penalty)) {
    throw std::invalid_argument("failure_penalty must be >= 0, got " + num(c.fitness.failure_penalty));
  }
  if (c.fitness.failure_penalty > 0 && !info->has_goal) {
    throw std::invalid_argument("failure_penalty: plant '" + c.plant + "' has no goal to end in");
  }
  if (!(c.fitness.goal_shaping >= 0) || !std::isfinite(c.fitness.goal_shaping)) {
    throw std::invalid_argument("goal_shaping must be >= 0, got " + num(c.fitness.goal_shaping));
  }
  if (c.fitness.goal_shaping > 0 && !info->pole_tip) {
    throw std::invalid_argument("goal_shaping: plant '" + c.plant + "' has no pole tip to raise");
  }
  if (c.deploy.shadow_first) dds::check_shadow_criteria(c.deploy.shadow);
  if (c.live.until_success < 0) throw std::invalid_argument("until_live_success must be >= 0 (0: the planned rounds only)");
  if (c.live.until_success > 0) {
    if (!info->has_goal) throw std::invalid_argument("until_live_success: plant '" + c.plant + "' has no goal to hold");
    if (!(c.data.record_seconds > 0)) throw std::invalid_argument("until_live_success needs record (it watches the live episodes over DDS)");
    if (!(c.search.seconds > 0)) throw std::invalid_argument("until_live_success needs search_seconds > 0 (the bound of the extra rounds)");
  }
  if (!info->observation_is_state && c.data.record_seconds > 0) {
    throw std::invalid_argument("plant '" + c.plant + "': record is not possible (its data must hold the full latent state, "
                                "which the observation topic does not carry); give data (`fuzzyrl dataset --plant " + c.plant + "`)");
  }
  if (info->history > 1 && c.search.method == SearchMethod::kFpsrl && c.search.fpsrl.features_path.empty()) {
    throw std::invalid_argument("plant '" + c.plant + "' with method fpsrl needs features (a feature lists file from "
                                "`fuzzyrl select-features --out`), or use method fgprl");
  }
  if (c.search.fpsrl.top < 0) throw std::invalid_argument("top must be >= 0");
  if (c.search.method == SearchMethod::kFgprl) {
    if (c.search.fgprl.population < 2) throw std::invalid_argument("population must be >= 2");
    if (c.search.fgprl.generations < 1) throw std::invalid_argument("generations must be >= 1");
    if (c.search.fgprl.tune_particles < 2 && c.search.fgprl.tune_iterations > 0) throw std::invalid_argument("tune_particles must be >= 2");
    if (c.search.fgprl.tune_iterations < 0) throw std::invalid_argument("tune_iterations must be >= 0");
    if (c.search.fgprl.max_rules < 1 || c.search.fgprl.max_rules > 16) throw std::invalid_argument("max_rules must be in 1..16");
  }
  if (!(c.deploy.margin >= 0) || !std::isfinite(c.deploy.margin)) throw std::invalid_argument("margin must be >= 0, got " + num(c.deploy.margin));
  if (c.search.fpsrl.rules < 1 || c.search.fpsrl.rules > 64) throw std::invalid_argument("rules must be in 1..64");
  if (c.search.fpsrl.particles < 2) throw std::invalid_argument("particles must be >= 2");
  if (c.search.rounds < 1) throw std::invalid_argument("rounds must be >= 1");
  if (c.search.fpsrl.iterations < 1) throw std::invalid_argument("iterations must be >= 1");
  if (c.fitness.n_states < 1) throw std::invalid_argument("n_states must be >= 1");
  if (c.search.fpsrl.lineages < 1) throw std::invalid_argument("lineages must be >= 1");
  if (c.search.fpsrl.best_lineage_after < 0) throw std::invalid_argument("best_lineage_after must be >= 0 (0: lineages take turns throughout)");
  if (c.search.fpsrl.best_lineage_after > 0 && c.search.fpsrl.lineages < 2) {
    throw std::invalid_argument("best_lineage_after needs lineages >= 2 (it picks the best of them)");
  }
  if (c.search.fpsrl.fresh_extra_swarm && (c.live.until_success <= 0 || c.search.method != SearchMethod::kFpsrl)) {
    throw std::invalid_argument("fresh_extra_swarm needs method fpsrl and until_live_success (it is the extra rounds' swarm)");
  }
  if (!(c.fitness.ib_setpoint >= 0 && c.fitness.ib_setpoint <= 100)) throw std::invalid_argument("ib_setpoint must be in [0, 100]");
  if (!(c.fitness.gamma >= 0 && c.fitness.gamma <= 1)) throw std::invalid_argument("gamma must be in [0, 1] (0: the paper's)");
  if (c.dds.domain < 0 || c.dds.domain > 232) throw std::invalid_argument("domain must be in 0..232, got " + std::to_string(c.dds.domain));
}

// The live goal after the search (live.until_success > 0): whether the active version
// held the goal in its newest until_success live episodes; summary "live_goal".
nlohmann::json judge_live_goal(const TrainerNodeConfig& cfg, Deployment& deploy, RunFiles& run, int rounds_done) {
  auto live_goal_streak = [&]() { return deploy.active_live().value_or(LiveTracker::Stats{}).success_streak; };
  // The search time ran out while the active version was on a live streak: its
  // episodes go on without the search, so the streak is watched to its end (the goal,
  // or a failed episode) instead of being cut off mid-run (seen in a full demo: 3 held
  // in a row at the time bound, then 5 of 5 after). Nothing is searched or published
  // meanwhile. Bounded: at most N - streak more episodes, within live.wait_s.
  bool met_after_search_time = false;
  if (const int streak = live_goal_streak(); !g_stop && streak > 0 && streak < cfg.live.until_success) {
    run.event("phase", {{"phase", "finish_live_streak"}, {"version", deploy.active()->version}, {"streak", streak},
                        {"episodes", cfg.live.until_success}});
    run.say("trainer: search time is up with v" + std::to_string(deploy.active()->version) + " on a streak of " +
            std::to_string(streak) + " held episodes; watching it to the end of its streak (at most " +
            num(cfg.live.wait_s) + " s)");
    dds::wait_for(
        [&] {
          const int now = live_goal_streak();
          return g_stop || now == 0 || now >= cfg.live.until_success;  // a failed episode resets it to 0
        },
        std::chrono::duration<double>(cfg.live.wait_s));
    met_after_search_time = live_goal_streak() >= cfg.live.until_success;
  }
  const int streak = live_goal_streak();
  const bool met = streak >= cfg.live.until_success;
  const nlohmann::json live_goal{{"episodes", cfg.live.until_success}, {"met", met}, {"streak", streak},
               {"version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)},
               {"extra_rounds", std::max(0, rounds_done - cfg.search.rounds)},
               {"met_after_search_time", met_after_search_time}};
  run.event("live_goal", live_goal);
  run.say(std::string("trainer: ") +
          (met ? "v" + std::to_string(deploy.active()->version) + " held the goal in its last " + std::to_string(streak) +
                     " live episodes"
               : "the goal was not held in " + std::to_string(cfg.live.until_success) +
                     " live episodes in a row within the search time (active version's streak " +
                     std::to_string(streak) + ")") +
          " after " + std::to_string(rounds_done) + " rounds");
  return live_goal;
}

}  // namespace

SearchMethod parse_search_method(const std::string& name) {
  if (name == "fpsrl") return SearchMethod::kFpsrl;
  if (name == "fgprl") return SearchMethod::kFgprl;
  throw std::invalid_argument("method must be fpsrl or fgprl, got '" + name + "'");
}

const char* search_method_name(SearchMethod method) { return method == SearchMethod::kFgprl ? "fgprl" : "fpsrl"; }

void request_trainer_stop() { g_stop.store(true); }

nlohmann::json run_trainer(const TrainerNodeConfig& cfg, const TrainerLog& log) {
  check_config(cfg);
  g_stop.store(false);
  RunFiles run(cfg.run_dir, log);
  const auto plant = plants::make_plant(cfg.plant);
  const policy::PlantSpec& spec = *policy::find_plant_spec(cfg.plant);
  if (cfg.search.method == SearchMethod::kFpsrl) (void)fpsrl_node_layout(cfg, spec, false);  // a bad features file fails now, not after training
  nlohmann::json summary{{"plant", cfg.plant}, {"method", search_method_name(cfg.search.method)},
                         {"optimizer", optimizer_name(cfg.search.optimizer)}, {"seed", cfg.seed},
                         {"run_dir", cfg.run_dir}, {"margin", cfg.deploy.margin}};
  run.say("trainer: plant " + cfg.plant + ", method " + search_method_name(cfg.search.method) + ", run dir " + cfg.run_dir + ", domain " +
          std::to_string(cfg.dds.domain));

  Deployment deploy(cfg, spec, run, [] { return g_stop.load(); });
  deploy.discover();
  LiveLink* const link = deploy.link();  // null offline

  // ---- 1. data ----
  Recording recording(cfg, *plant, run, [] { return g_stop.load(); });
  const std::string data_path = run.path("data.csv").string();
  if (cfg.data.record_seconds > 0) {
    summary["recorded"] = recording.record(deploy, data_path);
  } else {
    std::error_code ec;
    fs::copy_file(cfg.data.path, data_path, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("data '" + cfg.data.path + "': cannot copy into the run folder: " + ec.message());
  }
  const std::optional<std::uint64_t>& explore_version = recording.exploration_version();

  // ---- 2. world model ----
  SearchModel model(cfg, spec, run, data_path);
  summary["data"] = {{"path", data_path}, {"rows", model.data().rows}, {"source", cfg.data.path.empty() ? "recorded" : cfg.data.path}};
  summary["model"] = model.summary();
  if (g_stop) throw std::runtime_error("stopped");

  // ---- 3. search ----
  const bool from_data_rows = plants::plant_info(cfg.plant).evaluation_starts == plants::StartStates::kDatasetRows;
  const ResolvedSetup& resolved = model.resolved();
  auto model_fitness = [&](const policy::Policy& p) { return model.fitness(p); };
  double active_fitness = -std::numeric_limits<double>::infinity();
  if (deploy.active()) {
    active_fitness = model_fitness(*deploy.active());
    run.say("trainer: active policy v" + std::to_string(deploy.active()->version) + " has model fitness " + num(active_fitness));
  }
  summary["active_model_fitness_at_start"] = std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr);

  std::ofstream curve(run.path("curve.csv"), std::ios::trunc);
  curve << "round,iteration,evaluations,seconds,best,mean\n";
  const PolicyBatchFitness batch = [&](std::span<const policy::CompiledPolicy* const> ps, std::span<double> f) {
    model.score(ps, f, false);
  };
  // FPSRL's swarm hands each particle's personal best in f on entry (pso.hpp): the
  // engine stops a rollout that can no longer beat it (exact, the swarm moves the same).
  const PolicyBatchFitness swarm_batch = [&](std::span<const policy::CompiledPolicy* const> ps, std::span<double> f) {
    model.score(ps, f, cfg.search.fpsrl.prune);
  };
  const std::string fitness_text = "F~ over " + std::to_string(resolved.n_states) +
                                   (from_data_rows ? " start states (" + std::string(ib_starts_name(cfg.fitness.ib_starts)) + ")" : std::string(" start states")) +
                                   ", horizon " + std::to_string(resolved.horizon) + ", gamma " + num(resolved.gamma);
  const SearchInputs inputs{cfg, spec, model.data(), batch, swarm_batch, run, fitness_text};
  const std::unique_ptr<RoundSearch> search = cfg.search.method == SearchMethod::kFgprl ? make_fgprl_rounds(inputs) : make_fpsrl_rounds(inputs);
  std::uint64_t evaluations = 0;
  // What every published search result records, whatever the method: the round, the
  // budget so far, data, model, fitness set-up and the policy it replaces.
  const nlohmann::json model_states = [&] {
    FitnessSetup scored = model.setup();
    scored.n_states = resolved.n_states;
    return state_set_json(scored);
  }();
  auto search_provenance = [&](int round) {
    nlohmann::json fitness{{"n_states", resolved.n_states}, {"horizon", resolved.horizon}, {"gamma", resolved.gamma},
                           {"seed", cfg.seed}, {"states", "train"}};
    if (from_data_rows) fitness["ib_starts"] = ib_starts_name(cfg.fitness.ib_starts);
    if (from_data_rows && cfg.fitness.ib_starts == IbStarts::kLive) fitness["ib_setpoint"] = cfg.fitness.ib_setpoint;
    if (cfg.fitness.failure_penalty > 0) fitness["failure_penalty"] = cfg.fitness.failure_penalty;
    if (cfg.fitness.goal_shaping > 0) fitness["goal_shaping"] = cfg.fitness.goal_shaping;
    return nlohmann::json{{"method", search_method_name(cfg.search.method)}, {"optimizer", optimizer_name(cfg.search.optimizer)}, {"seed", cfg.seed}, {"round", round}, {"evaluations", evaluations},
                          {"model_fitness", search->best_fitness()}, {"model_states", model_states}, {"data", model.data_path()},
                          {"data_rows", model.data().rows},
                          {"data_fingerprint", std::to_string(dataset_fingerprint(model.data()))}, {"model", model.model_path()},
                          {"fitness", fitness},
                          {"previous_version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)},
                          {"previous_model_fitness", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}};
  };
  // Live selection (deployment.hpp): the model-fitness bar a new candidate must clear
  // stays where the last search result set it, so the search does not republish what
  // a reinstatement just replaced.
  auto reinstate_context = [&] {
    return nlohmann::json{{"evaluations", evaluations}, {"data", model.data_path()}, {"model", model.model_path()}};
  };
  // Data aggregation (beyond the paper): every `aggregate_every` rounds the transitions
  // recorded under the exploration and every searched version (inside the exploration's
  // observation box) become the data set, the world model is retrained on it, and the
  // best and the active policy are scored again on the new model.
  nlohmann::json aggregations = nlohmann::json::array();
  auto maybe_aggregate = [&](int round) {
    if (!link || cfg.data.aggregate_every <= 0 || !explore_version || (round + 1) % cfg.data.aggregate_every != 0 || g_stop) return;
    const std::string path = run.path("data_r" + std::to_string(round + 1) + ".csv").string();
    const auto [rows, trajs] = recording.aggregated(deploy, path);
    const double model_seconds = model.retrain(path, run.path("model_r" + std::to_string(round + 1) + ".json").string());
    const double old_best = search->best_fitness();
    search->rescore(model_fitness);
    if (deploy.active() && !deploy.is_exploration(deploy.active()->version)) active_fitness = model_fitness(*deploy.active());
    aggregations.push_back({{"round", round + 1}, {"rows", rows}, {"trajectories", trajs}, {"data", path},
                            {"model", model.model_path()}, {"model_seconds", model_seconds},
                            {"best_model_fitness_before", old_best}, {"best_model_fitness_after", search->best_fitness()},
                            {"active_model_fitness_after", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}});
    run.event("aggregated", aggregations.back());
    run.say("trainer: aggregated " + std::to_string(rows) + " transitions (exploration and deployed versions), model "
            "retrained in " + num(model_seconds) + " s; best F~ " + num(old_best) + " -> " + num(search->best_fitness()));
  };
  const double t_search = run.elapsed();
  int rounds_done = 0;
  // Whether to run round `round` (0-based): the planned rounds, then, with
  // until_live_success, more while the active version has not held the goal in its
  // newest live episodes. Within search_seconds either way.
  auto live_goal_streak = [&]() { return deploy.active_live().value_or(LiveTracker::Stats{}).success_streak; };
  auto another_round = [&](int round) {
    if (g_stop) return false;
    if (cfg.search.seconds > 0 && run.elapsed() - t_search >= cfg.search.seconds) return false;
    if (round < cfg.search.rounds) return true;
    if (cfg.live.until_success <= 0) return false;
    if (live_goal_streak() >= cfg.live.until_success) return false;
    if (round == cfg.search.rounds) {
      run.event("phase", {{"phase", "search_until_live_success"}, {"episodes", cfg.live.until_success},
                          {"version", deploy.active() ? nlohmann::json(deploy.active()->version) : nlohmann::json(nullptr)}});
      run.say("trainer: the planned rounds are done; searching on until the active version holds the goal in " +
              std::to_string(cfg.live.until_success) + " live episodes in a row (at most " +
              num(cfg.search.seconds) + " s of search in all)");
    }
    return true;
  };
  // In the extra rounds a version on a live streak is left to run: only one whose
  // newest complete episode did not hold the goal is replaced. Otherwise every data
  // aggregation, which rescores the best and the active on a new model, would swap in a
  // new version before the old one had run its N episodes (seen in a full demo: 18
  // versions, none with 5 episodes).
  auto may_replace_active = [&](int round) {
    if (round < cfg.search.rounds) return true;
    const std::optional<LiveTracker::Stats> live = deploy.active_live();
    return !live || (live->episodes > 0 && live->success_streak == 0);
  };
  auto round_label = [&](int round) {
    // Appended piece by piece: GCC 12 reports `"/" + std::string` inlined here as an
    // overlapping memcpy (-Wrestrict, GCC bug 105329).
    std::string label = std::to_string(round + 1);
    if (round < cfg.search.rounds) {
      label += '/';
      label += std::to_string(cfg.search.rounds);
    } else {
      label += " (extra)";
    }
    return label;
  };
  for (int round = 0; another_round(round); ++round) {
    RoundContext context;
    context.round = round;
    context.curve = &curve;
    context.evaluations = evaluations;
    context.started_at = run.elapsed();
    if (cfg.search.seconds > 0) context.max_seconds = std::max(1.0, cfg.search.seconds - (run.elapsed() - t_search));
    const RoundReport report = search->run_round(context);
    curve.flush();
    evaluations += report.evaluations;
    ++rounds_done;
    const double best_fitness = search->best_fitness();
    nlohmann::json event = report.event;
    event.update({{"round", round}, {"evaluations", evaluations}, {"best_model_fitness", best_fitness},
                  {"active_model_fitness", std::isfinite(active_fitness) ? nlohmann::json(active_fitness) : nlohmann::json(nullptr)}});
    run.event("search", event);
    run.say("trainer: round " + round_label(round) + report.round_note + ": " + std::to_string(evaluations) +
            " evaluations, best F~ " + num(best_fitness) + report.best_note + ", active F~ " +
            (std::isfinite(active_fitness) ? num(active_fitness) : std::string("none")));
    for (const std::string& note : report.notes) run.say(note);
    // The same decision for every method; taken again after a data aggregation, which
    // scores the candidate and the active policy on the new model.
    auto replaces = [&] { return search->beats(active_fitness, cfg.deploy.margin) && may_replace_active(round); };
    if (replaces()) deploy.await_live_episodes();
    deploy.maybe_reinstate(reinstate_context());
    maybe_aggregate(round);
    if (replaces()) {
      nlohmann::json prov = search_provenance(round);
      prov.update(search->provenance());
      const std::uint64_t version = deploy.next_version();
      const std::string outcome = deploy.publish(*search->best(), prov);
      search->published(version);
      if (outcome == "live" || !link) active_fitness = search->best_fitness();
    }
  }
  curve.close();
  if (cfg.live.until_success > 0) summary["live_goal"] = judge_live_goal(cfg, deploy, run, rounds_done);

  // The last search result has had no live episodes yet: watch it (bounded), then
  // the same check once more.
  if (link && cfg.live.episodes > 0 && deploy.active() && !g_stop && !deploy.is_exploration(deploy.active()->version)) {
    const std::uint64_t watched = deploy.active()->version;
    run.event("phase", {{"phase", "live_check"}, {"version", watched}, {"episodes", cfg.live.episodes}});
    run.say("trainer: watching v" + std::to_string(watched) + " live for " + std::to_string(cfg.live.episodes) +
            " complete episodes (at most " + num(cfg.live.wait_s) + " s)");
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
    if (cfg.data.aggregate_every > 0) summary["aggregations"] = aggregations;
    summary["reinstated"] = deploy.reinstated();
  }

  // ---- 4. front and summary ----
  // Points {version, complexity, model_fitness}: FPSRL what was published; FGPRL
  // every member of the merged Pareto front (version null unless it was published).
  const nlohmann::json front = search->front(deploy.published());
  std::ofstream(run.path("front.json")) << nlohmann::json{{"format", "fuzzyrl.front"}, {"format_version", 1}, {"plant", cfg.plant}, {"method", search_method_name(cfg.search.method)}, {"points", front}}.dump(2) << "\n";
  summary["published"] = deploy.published();
  summary["evaluations"] = evaluations;
  summary["pruned_evaluations"] = model.pruned_evaluations();
  model.rank_stats().add_to_summary(summary);
  summary["rounds"] = rounds_done;
  search->summarize(summary);
  summary["search_seconds"] = run.elapsed() - t_search;
  summary["best_model_fitness"] =
      std::isfinite(search->best_fitness()) ? nlohmann::json(search->best_fitness()) : nlohmann::json(nullptr);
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
