#pragma once
// The trainer node's search as a strategy behind one round interface. The node runs
// rounds and, after each, treats every method the same way: it waits for the active
// version's live episodes, reinstates, aggregates data and publishes the candidate
// when it beats the active policy. What a method keeps between rounds lives in its
// strategy:
//   - FPSRL (make_fpsrl_rounds): each round continues one lineage's search (PSO or
//     CMA-ES, optimizer.hpp) for `iterations`; lineages take the rounds in turn, or
//     the best one leads (best_lineage_after); a stalled lineage restarts from its
//     best (restart_stalled); the extra rounds may run a lineage of their own
//     (fresh_extra_swarm). The candidate is the best of all lineages.
//   - FGPRL (make_fgprl_rounds): one GP run per round (its own derived seed; the GP
//     has no per-generation hook), its fronts merged into one Pareto archive whose
//     best member is the candidate; a simpler tree of the same F~ is a candidate too.
// A further method (or optimizer seam) is one more strategy; the node does not change.
//
// Thread contract: the node's thread only; not real-time safe. Allocates.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/policy.hpp"
#include "trainer/fpsrl/encoding.hpp"
#include "trainer/fpsrl/fpsrl.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::trainer {

// What the node hands a strategy once: the configuration, the plant's spec, the data
// set (its observed ranges bound the parameters; read at construction only) and the
// model fitness. The batch functions stay valid when the node retrains the model:
// they score on whichever model is current.
struct SearchInputs {
  const TrainerNodeConfig& cfg;
  const policy::PlantSpec& spec;
  const plants::Dataset& data;
  PolicyBatchFitness batch;          // F~ of each policy
  PolicyBatchFitness floored_batch;  // the same, each entry's floor in f on entry (pruned when cfg.prune)
  RunFiles& run;
  std::string fitness_text;  // "F~ over 50 start states, horizon 500, gamma 0.994", for the log
};

// One round's place in the run.
struct RoundContext {
  int round = 0;                  // 0-based
  std::ostream* curve = nullptr;  // curve.csv: the strategy appends the round's rows
  std::uint64_t evaluations = 0;  // spent before this round
  double started_at = 0.0;        // run seconds at the round's start
  double max_seconds = 0.0;       // what is left of search_seconds (0: no bound)
};

// What a round reports for the node's "search" event and log line.
struct RoundReport {
  std::uint64_t evaluations = 0;                    // spent in this round
  nlohmann::json event = nlohmann::json::object();  // the method's fields of the event
  std::string round_note;                           // after the round in the log line, e.g. " (lineage 2, F~ -3.1)"
  std::string best_note;                            // after the best F~, e.g. " (complexity 43, front of 5)"
  std::vector<std::string> notes;                   // more log lines after it
};

class RoundSearch {
 public:
  virtual ~RoundSearch() = default;

  virtual RoundReport run_round(const RoundContext& context) = 0;
  // Whether the candidate should replace a policy of model fitness `active`.
  virtual bool beats(double active, double margin) const { return best_ && best_fitness_ > active + margin; }
  // The world model changed: every remembered score is taken again with `fitness`.
  virtual void rescore(const std::function<double(const policy::Policy&)>& fitness) = 0;
  // The method's part of the candidate's provenance.
  virtual nlohmann::json provenance() const = 0;
  // The candidate went out under `version` (whatever the controller said).
  virtual void published(std::uint64_t /*version*/) {}
  // The method's fields of summary.json, and front.json's points given what was
  // published (the summary's "published").
  virtual void summarize(nlohmann::json& summary) const = 0;
  virtual nlohmann::json front(const nlohmann::json& published) const = 0;

  const std::optional<policy::Policy>& best() const { return best_; }
  double best_fitness() const { return best_fitness_; }

 protected:
  std::optional<policy::Policy> best_;
  double best_fitness_ = -std::numeric_limits<double>::infinity();
};

// Both announce the search (a "phase" event and a log line) and throw
// std::invalid_argument for a configuration their method refuses.
std::unique_ptr<RoundSearch> make_fpsrl_rounds(const SearchInputs& inputs);
std::unique_ptr<RoundSearch> make_fgprl_rounds(const SearchInputs& inputs);

// FPSRL's layout: a plant without a history window (the cart-pole, the mountain car)
// `rules` rules over all its inputs; the IB one rule base per action over the first
// `top` (0 = all) features of its list in `features_path`. Throws
// std::invalid_argument naming the file or the list.
PolicyLayout fpsrl_node_layout(const TrainerNodeConfig& cfg, const policy::PlantSpec& spec, bool mirrored);

}  // namespace fuzzyrl::trainer
