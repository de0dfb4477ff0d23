// FPSRL in the trainer node's rounds (round_search.hpp): lineages of continued
// searches over one FlatEncoding.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "plants/registry.hpp"
#include "trainer/fpsrl/encoding.hpp"
#include "trainer/fpsrl/fpsrl.hpp"
#include "trainer/node/round_search.hpp"
#include "trainer/optimizer/optimizer.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {

PolicyLayout fpsrl_node_layout(const TrainerNodeConfig& cfg, const policy::PlantSpec& spec, bool mirrored) {
  if (plants::plant_info(cfg.plant).history == 1)
    return full_layout(spec, static_cast<std::size_t>(cfg.search.fpsrl.rules), mirrored);
  FeatureLists lists;
  try {
    lists = read_feature_lists(cfg.search.fpsrl.features_path);
  } catch (const std::exception& e) {
    throw std::invalid_argument("features '" + cfg.search.fpsrl.features_path + "': " + e.what());
  }
  if (lists.plant != spec.name)
    throw std::invalid_argument("features '" + cfg.search.fpsrl.features_path + "' is for plant '" + lists.plant + "'");
  if (lists.per_action.size() != spec.actions.size()) {
    throw std::invalid_argument("features '" + cfg.search.fpsrl.features_path +
                                "': " + std::to_string(lists.per_action.size()) + " lists for " +
                                std::to_string(spec.actions.size()) + " actions");
  }
  PolicyLayout layout{spec.name, {}};
  for (std::size_t a = 0; a < spec.actions.size(); ++a) {
    auto list = lists.per_action[a];
    if (cfg.search.fpsrl.top > 0) {
      if (list.size() < static_cast<std::size_t>(cfg.search.fpsrl.top)) {
        throw std::invalid_argument("top " + std::to_string(cfg.search.fpsrl.top) + ": the list of " +
                                    spec.actions[a].name + " in '" + cfg.search.fpsrl.features_path + "' has only " +
                                    std::to_string(list.size()) + " features");
      }
      list.resize(static_cast<std::size_t>(cfg.search.fpsrl.top));
    }
    layout.bases.push_back(
        RuleBaseLayout{spec.actions[a].name, list, static_cast<std::size_t>(cfg.search.fpsrl.rules), false});
  }
  return layout;
}

namespace {

// Mirrored pairs halve the search space (the cart-pole's odd symmetry); an odd rule
// count cannot be mirrored and runs the paper's plain layout.
bool mirrored_layout(const TrainerNodeConfig& cfg) {
  return plants::plant_info(cfg.plant).mirror_symmetric && cfg.search.fpsrl.mirror && cfg.search.fpsrl.rules % 2 == 0;
}

class FpsrlRounds final : public RoundSearch {
 public:
  explicit FpsrlRounds(const SearchInputs& in)
      : cfg_(in.cfg),
        spec_(in.spec),
        floored_batch_(in.floored_batch),
        mirrored_(mirrored_layout(in.cfg)),
        encoding_(in.spec, fpsrl_node_layout(in.cfg, in.spec, mirrored_), observed_input_ranges(in.data, in.spec)),
        optimizer_(in.cfg.search.optimizer),
        // With fresh_extra_swarm the extra rounds are one more lineage, the last.
        lineages_(
            static_cast<std::size_t>(in.cfg.search.fpsrl.lineages + (in.cfg.search.fpsrl.fresh_extra_swarm ? 1 : 0))) {
    in.run.event("phase",
                 {{"phase", "search"}, {"dimension", encoding_.dimension()}, {"complexity", encoding_.complexity()}});
    in.run.say("trainer: FPSRL, " + std::to_string(cfg_.search.fpsrl.rules) + (mirrored_ ? " mirrored" : "") +
               " rules (complexity " + std::to_string(encoding_.complexity()) + ", " +
               std::to_string(encoding_.dimension()) + " parameters), " + std::to_string(cfg_.search.fpsrl.particles) +
               " particles, " + std::to_string(cfg_.search.rounds) + " rounds of " +
               std::to_string(cfg_.search.fpsrl.iterations) + " iterations" +
               (cfg_.search.fpsrl.lineages > 1 ? " in " + std::to_string(cfg_.search.fpsrl.lineages) + " lineages"
                                               : std::string()) +
               "; " + in.fitness_text);
  }

  RoundReport run_round(const RoundContext& ctx) override {
    const int round = ctx.round;
    const std::size_t lin = lineage_of_round(round);
    Lineage& lineage = lineages_[lin];
    OptimizerConfig search;
    search.kind = optimizer_;
    PsoConfig& pso = search.pso;
    pso.particles = static_cast<std::size_t>(cfg_.search.fpsrl.particles);
    pso.max_iterations = static_cast<std::size_t>(cfg_.search.fpsrl.iterations);
    if (optimizer_ == Optimizer::kCmaes) {
      // The swarm's budget per round, in CMA-ES generations of its own population.
      pso.max_iterations = 0;
      pso.max_evaluations = static_cast<std::uint64_t>(cfg_.search.fpsrl.particles) *
                            static_cast<std::uint64_t>(cfg_.search.fpsrl.iterations);
    }
    pso.topology = cfg_.search.fpsrl.topology;
    pso.seed = child_seed(cfg_.seed, SeedStream::kPsoRound, static_cast<std::uint64_t>(round));
    pso.max_seconds = ctx.max_seconds;
    // The lineage's search goes on where its last round stopped (its first round
    // starts fresh from this round's seed); a restarted lineage (restart_stalled)
    // starts its fresh search from its best.
    const bool restart = lineage.search.empty() && !lineage.position.empty();
    const double before = lineage.fitness;
    const FpsrlResult r =
        run_fpsrl(encoding_, spec_, floored_batch_, search,
                  restart ? std::span<const double>(lineage.position) : std::span<const double>(), &lineage.search);
    for (const auto& pt : r.search.curve) {
      *ctx.curve << round << "," << pt.iteration << "," << (ctx.evaluations + pt.evaluations) << ","
                 << num(ctx.started_at + pt.seconds) << "," << num(std::max(pt.best, best_fitness_)) << ","
                 << num(pt.mean) << "\n";
    }
    if (r.fitness > lineage.fitness) {
      lineage.fitness = r.fitness;
      lineage.best = r.policy;
      lineage.position = r.search.best_position;
    }
    if (r.fitness > best_fitness_) {
      best_fitness_ = r.fitness;
      best_ = r.policy;
    }
    RoundReport report;
    report.evaluations = r.search.evaluations;
    report.event = {{"lineage", lin}, {"round_model_fitness", r.fitness}, {"restarted", restart}};
    if (cfg_.search.fpsrl.lineages > 1)
      report.round_note = " (lineage " + std::to_string(lin + 1) + ", F~ " + num(r.fitness) + ")";
    const bool stalled = std::isfinite(before) && !(r.fitness - before > 1e-3 * std::abs(before));
    if (cfg_.search.fpsrl.restart_stalled && stalled) {
      lineage.search = SearchState{};  // its next round starts afresh from its best
      ++restarts_;
      report.notes.push_back("trainer: lineage " + std::to_string(lin + 1) + " stalled (F~ " + num(before) + " -> " +
                             num(r.fitness) + "): its next round starts a fresh swarm from its best");
    }
    return report;
  }

  void rescore(const std::function<double(const policy::Policy&)>& fitness) override {
    // The best is one of the lineages' bests; on the new model another may lead.
    best_fitness_ = -std::numeric_limits<double>::infinity();
    for (Lineage& l : lineages_) {
      l.search.rescore();  // its personal bests were scored on the old model
      if (!l.best) continue;
      l.fitness = fitness(*l.best);
      if (l.fitness > best_fitness_) {
        best_fitness_ = l.fitness;
        best_ = l.best;
      }
    }
  }

  nlohmann::json provenance() const override {
    return {{"rules", cfg_.search.fpsrl.rules},
            {"mirrored", mirrored_},
            {"particles", cfg_.search.fpsrl.particles},
            {"complexity", encoding_.complexity()},
            {"lineages", cfg_.search.fpsrl.lineages},
            {"best_lineage_after", cfg_.search.fpsrl.best_lineage_after},
            {"fresh_extra_swarm", cfg_.search.fpsrl.fresh_extra_swarm},
            {"restart_stalled", cfg_.search.fpsrl.restart_stalled}};
  }

  void summarize(nlohmann::json& summary) const override { summary["restarts"] = restarts_; }

  // What was published, at the layout's complexity.
  nlohmann::json front(const nlohmann::json& published) const override {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : published) {
      if (p.contains("model_fitness")) {
        points.push_back(
            {{"version", p["version"]}, {"complexity", p["complexity"]}, {"model_fitness", p["model_fitness"]}});
      }
    }
    return points;
  }

 private:
  // One independent search and the best it found (a round continues it from there).
  struct Lineage {
    std::optional<policy::Policy> best;
    double fitness = -std::numeric_limits<double>::infinity();
    SearchState search;            // its swarm (or CMA-ES search)
    std::vector<double> position;  // its best, encoded
  };

  // Which lineage a round continues: the extra rounds' own (fresh_extra_swarm), in
  // turn, or in the tournament's second part the best so far (the first on a tie).
  std::size_t lineage_of_round(int round) const {
    if (cfg_.search.fpsrl.fresh_extra_swarm && round >= cfg_.search.rounds)
      return static_cast<std::size_t>(cfg_.search.fpsrl.lineages);
    if (cfg_.search.fpsrl.best_lineage_after == 0 || round < cfg_.search.fpsrl.best_lineage_after) {
      return static_cast<std::size_t>(round % cfg_.search.fpsrl.lineages);
    }
    const auto planned_end = lineages_.begin() + cfg_.search.fpsrl.lineages;
    return static_cast<std::size_t>(
        std::max_element(lineages_.begin(), planned_end,
                         [](const Lineage& a, const Lineage& b) { return a.fitness < b.fitness; }) -
        lineages_.begin());
  }

  const TrainerNodeConfig& cfg_;
  const policy::PlantSpec& spec_;
  PolicyBatchFitness floored_batch_;
  bool mirrored_;
  FlatEncoding encoding_;
  Optimizer optimizer_;
  std::vector<Lineage> lineages_;
  int restarts_ = 0;
};

}  // namespace

std::unique_ptr<RoundSearch> make_fpsrl_rounds(const SearchInputs& inputs) {
  return std::make_unique<FpsrlRounds>(inputs);
}

}  // namespace fuzzyrl::trainer
