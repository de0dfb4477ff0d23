// FGPRL in the trainer node's rounds (round_search.hpp): one GP run per round, the
// fronts merged into one Pareto archive.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trainer/fgprl/fgprl.hpp"
#include "trainer/fgprl/tree.hpp"
#include "trainer/node/round_search.hpp"
#include "trainer/optimizer/optimizer.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {
namespace {

fgprl::FgprlConfig gp_config(const TrainerNodeConfig& cfg, const policy::PlantSpec& spec) {
  fgprl::FgprlConfig gp;
  gp.population = static_cast<std::size_t>(cfg.search.fgprl.population);
  gp.generations = static_cast<std::size_t>(cfg.search.fgprl.generations);
  gp.limits.max_rules = static_cast<std::size_t>(cfg.search.fgprl.max_rules);
  // Room for every rule base at the rule and dimension limits (as `fuzzyrl fgprl`).
  gp.limits.max_nodes = 1 + spec.actions.size() * (2 + gp.limits.max_rules * (2 + 4 * gp.limits.max_dims));
  gp.tune_particles = static_cast<std::size_t>(std::max(cfg.search.fgprl.tune_particles, 2));
  gp.tune_iterations = static_cast<std::size_t>(cfg.search.fgprl.tune_iterations);
  gp.tune_optimizer = cfg.search.optimizer;
  fgprl::check_config(gp, spec.actions.size());  // std::invalid_argument naming the field
  return gp;
}

class FgprlRounds final : public RoundSearch {
 public:
  explicit FgprlRounds(const SearchInputs& in)
      : cfg_(in.cfg),
        spec_(in.spec),
        batch_(in.batch),
        bounds_(in.spec, observed_input_ranges(in.data, in.spec)),
        gp_(gp_config(in.cfg, in.spec)) {
    in.run.event("phase", {{"phase", "search"},
                           {"method", "fgprl"},
                           {"population", cfg_.search.fgprl.population},
                           {"generations", cfg_.search.fgprl.generations}});
    in.run.say("trainer: FGPRL, population " + std::to_string(cfg_.search.fgprl.population) + " x " +
               std::to_string(cfg_.search.fgprl.generations) + " generations per round, " +
               std::to_string(cfg_.search.rounds) + " rounds, max " + std::to_string(cfg_.search.fgprl.max_rules) +
               " rules, tuning " + std::to_string(gp_.tune_particles) + " x " + std::to_string(gp_.tune_iterations) +
               " per front member; " + in.fitness_text);
  }

  RoundReport run_round(const RoundContext& ctx) override {
    gp_.seed = child_seed(cfg_.seed, SeedStream::kGpRound, static_cast<std::uint64_t>(ctx.round));
    const fgprl::FgprlResult r = fgprl::run_fgprl(spec_, bounds_, batch_, gp_);
    for (const auto& g : r.curve) {
      *ctx.curve << ctx.round << "," << g.generation << "," << (ctx.evaluations + g.evaluations) << ","
                 << num(ctx.started_at + g.seconds) << ","
                 << num(std::max({g.best_fitness, best_fitness_, archive_.best_fitness()})) << ",nan\n";
    }
    for (const auto& m : r.front) archive_.offer(m.tree, m.complexity, m.fitness);
    for (const auto& m : r.tuned_front) archive_.offer(m.tree, m.complexity, m.fitness);
    RoundReport report;
    report.evaluations = r.evaluations + r.tune_evaluations;
    simpler_ = false;
    if (archive_.size() > 0) {
      // Sorted by complexity with fitness strictly increasing: the last is the best.
      const fgprl::Member& top = archive_.members().back();
      // A simpler tree of the same F~ displaces the best from the front: it is the
      // better policy to read and sign off, so it is a candidate too (without the margin).
      simpler_ = best_ && top.fitness == best_fitness_ && top.complexity < best_complexity_;
      if (top.fitness > best_fitness_ || simpler_) {
        best_fitness_ = top.fitness;
        best_complexity_ = top.complexity;
        best_ = fgprl::to_policy(top.tree, spec_);
      }
      top_ = {top.complexity, top.fitness, 0};
      report.best_note =
          " (complexity " + std::to_string(top.complexity) + ", front of " + std::to_string(archive_.size()) + ")";
    }
    report.event = {{"front_size", archive_.size()}};
    return report;
  }

  bool beats(double active, double margin) const override {
    return best_ && (best_fitness_ > active + margin || (simpler_ && best_fitness_ >= active));
  }

  void rescore(const std::function<double(const policy::Policy&)>& fitness) override {
    if (best_) best_fitness_ = fitness(*best_);
  }

  nlohmann::json provenance() const override {
    return {{"population", cfg_.search.fgprl.population},
            {"generations", cfg_.search.fgprl.generations},
            {"max_rules", cfg_.search.fgprl.max_rules},
            {"gp_seed", gp_.seed},
            {"tune", {{"particles", gp_.tune_particles}, {"iterations", gp_.tune_iterations}}},
            {"front_size", archive_.size()},
            {"complexity", top_.complexity}};
  }

  void published(std::uint64_t version) override { published_.push_back({top_.complexity, top_.fitness, version}); }

  void summarize(nlohmann::json& summary) const override { summary["front_size"] = archive_.size(); }

  // Every member of the merged front, with its version when it was published (null if not).
  nlohmann::json front(const nlohmann::json& /*published*/) const override {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& m : archive_.members()) {
      nlohmann::json version = nullptr;
      for (const auto& p : published_) {
        if (p.complexity == m.complexity && p.fitness == m.fitness) version = p.version;
      }
      points.push_back({{"version", version}, {"complexity", m.complexity}, {"model_fitness", m.fitness}});
    }
    return points;
  }

 private:
  struct Point {
    int complexity = 0;
    double fitness = 0.0;
    std::uint64_t version = 0;
  };

  const TrainerNodeConfig& cfg_;
  const policy::PlantSpec& spec_;
  PolicyBatchFitness batch_;
  fgprl::FloatBounds bounds_;
  fgprl::FgprlConfig gp_;
  fgprl::ParetoArchive archive_;
  Point top_;                // the archive's best after the last round
  int best_complexity_ = 0;  // of the front member best_ was made from
  bool simpler_ = false;     // the last round's best is a simpler tree of the same F~
  std::vector<Point> published_;
};

}  // namespace

std::unique_ptr<RoundSearch> make_fgprl_rounds(const SearchInputs& inputs) {
  return std::make_unique<FgprlRounds>(inputs);
}

}  // namespace fuzzyrl::trainer
