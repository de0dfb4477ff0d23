#pragma once
// The trainer node (issue 9): learns policies from plant data and hot-swaps the
// better ones into a running controller over DDS.
//
// Each phase is a unit with its own state; run_trainer() runs them in turn.
//   0. discover (deployment.hpp): the controller, what it runs; later the publishing
//      and live selection.
//   1. data (recording.hpp): a data set file (--data; the only way for the IB, whose
//      data must hold the full latent state), or recorded live (cart-pole, mountain
//      car): the node publishes the exploration policy (exploration.hpp) on
//      fuzzyrl/policy, waits until the controller's status reports it active, then
//      pairs observation k, the action answering k (computed by that policy version,
//      not HOLD) and observation k + 1 of the same episode into one transition, for
//      `data.record_seconds`. Written as data.csv in the format of `fuzzyrl dataset`
//      (plants/dataset/dataset.hpp).
//   2. world model (search_model.hpp): train_world_model() on the data -> model.json,
//      and the search's fitness engine on it.
//   3. search: rounds of a RoundSearch (round_search.hpp): FPSRL (trainer/fpsrl),
//      each round continuing the search of its lineage (`search.fpsrl.lineages`
//      independent searches take the rounds in turn; the best of all is the
//      candidate), scored by the model fitness F~ (trainer/fitness); or FGPRL
//      (trainer/fgprl): one GP run per round, the tuned fronts merged into one Pareto
//      archive whose best member is the round's candidate.
//      After each round, when the best candidate's F~ beats the active policy's F~
//      by more than `deploy.margin` (FGPRL also: when the front's best became a
//      simpler tree of the same F~), it is published with the next version, and the node
//      waits (bounded) for the controller's status to report that version active
//      ("live") or rejected (with the controller's reason).
//      Live selection (optional, live.episodes > 0): after each round and once after
//      the search, a version that runs worse live than an earlier searched one is
//      replaced by that one again (a new version, method "reinstated"; see the config).
//      Data aggregation (optional, data.aggregate_every > 0, with record): every few
//      rounds the model is retrained on the exploration plus what the deployed versions ran.
//      Until live success (optional, live.until_success > 0): after the planned rounds,
//      more rounds until the active version swung up and held the pole in its newest
//      live episodes, within search.seconds.
//   4. the run folder: data.csv, model.json, policies/v<N>.json (the policy, with a
//      compact provenance) and policies/v<N>.provenance.json (data, model, method,
//      seed, evaluations, model fitness, complexity, outcome), curve.csv (learning
//      curve), front.json (complexity vs model fitness: FPSRL of what was published,
//      FGPRL of every member of the merged front, version null if not published),
//      events.jsonl (one JSON object per event, for the demo and scripts),
//      trainer.log (the human log) and summary.json.
//
// Thread contract: run_trainer() runs on the calling thread (the DDS listeners run
// on Fast DDS threads and only store samples under a mutex). It allocates and
// throws std::invalid_argument for a bad configuration (naming the field) and
// std::runtime_error when data, DDS or the controller fail.
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "idl/shadow_gate.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/node/exploration.hpp"
#include "trainer/optimizer/optimizer.hpp"

namespace fuzzyrl::trainer {

// The search method: the paper's two (trainer/fpsrl, trainer/fgprl).
enum class SearchMethod { kFpsrl, kFgprl };
// "fpsrl" / "fgprl"; throws std::invalid_argument naming anything else.
SearchMethod parse_search_method(const std::string& name);
const char* search_method_name(SearchMethod method);

// The node's configuration, one part per phase in the order they run.
struct TrainerNodeConfig {
  std::string plant = "cartpole";
  std::string run_dir;  // required: the run folder (the CLI picks one under the runs root)
  std::uint64_t seed = 1;
  int threads = 0;      // fitness and model threads; 0 = all cores

  // Discover: the controller over DDS.
  struct Dds {
    bool publish = true;                // false: offline (no DDS at all; data.path only)
    int domain = 0;
    double discovery_timeout_s = 20.0;  // controller's policy reader and status writer
    double confirm_timeout_s = 10.0;    // a published version to show up in the status
  } dds;

  // Record: the data set.
  struct Data {
    std::string path;            // either this ... (the only way for the IB: its data must hold the full state)
    double record_seconds = 0.0; // ... or record this long from the live topics
    ExplorationKind exploration = ExplorationKind::kUniform;  // the recording's policy (exploration.hpp)
    // Data aggregation (beyond the paper; with record only): every `aggregate_every`
    // rounds, retrain the world model on everything recorded so far (exploration and the
    // deployed versions' transitions inside the exploration's observation range) and
    // rescore the best and active policies on it. 0: off.
    int aggregate_every = 0;
  } data;

  // Model: the world model's training.
  struct Model {
    int epochs = 0;    // 0 = default_train_config()
    int patience = 0;  // 0 = default
  } model;

  // The model fitness F~ the search scores on.
  struct Fitness {
    int n_states = 50;
    int horizon = 0;             // 0 = the paper's (cart-pole 500)
    double gamma = 0;            // 0 = the paper's (cart-pole 0.994, IB 0.97); 1: the undiscounted return
    IbStarts ib_starts = IbStarts::kWindow;  // IB start rows (FitnessSetup)
    double ib_setpoint = 50;     // IB "live" starts: the live plant's setpoint
    double failure_penalty = 0;  // cart-pole, beyond the paper: FitnessSetup::failure_penalty (0: the paper's F)
    double goal_shaping = 0;     // cart-pole, beyond the paper: FitnessSetup::goal_shaping (0: the paper's F)
  } fitness;

  // Search: rounds of the method (round_search.hpp), a publish check after each.
  struct Search {
    SearchMethod method = SearchMethod::kFpsrl;
    // The optimizer: the paper's swarm or CMA-ES with IPOP restarts (fpsrl.particles x
    // fpsrl.iterations evaluations per round, one search per lineage continued across
    // the rounds as the swarm is). FPSRL's rounds and FGPRL's tuning.
    Optimizer optimizer = Optimizer::kPso;
    int rounds = 6;
    double seconds = 0.0;  // > 0: stop searching after this long
    struct Fpsrl {
      int rules = 4;       // rules of the cart-pole layout
      bool mirror = true;  // rules in mirrored pairs (FlatEncoding; needs an even rule count)
      int particles = 40;
      int iterations = 15;  // PSO iterations per round
      PsoTopology topology = PsoTopology::kRing;
      // Independent lineages: round r continues the swarm of lineage r % lineages (its
      // first round starts it fresh). Where one swarm stalls varies widely with its seed
      // (docs/notes/node.md); several lineages trade depth for that spread.
      int lineages = 1;
      // A tournament of lineages (with lineages > 1; 0: off): after this many rounds of
      // taking turns, every further round (the extra rounds too, unless
      // fresh_extra_swarm) continues the lineage with the best model fitness. Measured
      // not better than one swarm: a swarm's standing after 20,000 evaluations did not
      // predict where it ended (docs/notes/node.md).
      int best_lineage_after = 0;
      // With live.until_success: the extra rounds run a new swarm of their own (one
      // more lineage, fresh from its own seed) instead of continuing the planned rounds'
      // swarm, which has mostly stalled by then. A second draw, not more of the first;
      // its best replaces the active version only if it beats the best so far by the
      // margin. Measured no better than continuing in four full demos (docs/notes/node.md).
      bool fresh_extra_swarm = false;
      // Restart a stalled swarm: when a round improved its lineage's best by less than
      // 0.1 % of its size, that lineage's next round starts a fresh swarm (its own seed)
      // with the best position as one of its particles. A constricted swarm that has
      // collapsed onto one optimum does not leave it again (docs/notes/node.md).
      bool restart_stalled = false;
      // Stop a particle's model rollouts once they can no longer beat its personal best
      // (FitnessEngine::evaluate's floors). Exact: the swarm, its policies and its
      // curve's best are the same with it off; only the time differs.
      bool prune = true;
      // On the IB: the inputs of each rule base from a feature lists file
      // (`fuzzyrl select-features --out`), the first `top` of each (0 = all).
      std::string features_path;
      int top = 0;
    } fpsrl;
    // FGPRL: `rounds` independent runs (seeds derived from `seed` and the round) of
    // `population` x `generations` each (generation 0 included) plus the Gaussian local
    // search and a tuning of each front member (`tune_particles` x `tune_iterations`);
    // the fronts are merged into one Pareto archive and its best member is the
    // candidate after each round (fgprl.hpp has no per-generation hook).
    struct Fgprl {
      int population = 40;
      int generations = 8;
      int tune_particles = 10;
      int tune_iterations = 5;  // 0 = no tuning
      int max_rules = 4;        // rule slots per rule base
    } fgprl;
  } search;

  // Deploy: publishing to the controller.
  struct Deploy {
    double margin = 1.0;  // publish when F~(candidate) > F~(active) + margin
    // Shadow promotion: while the controller runs an active version, every candidate
    // except the exploration policy is first published as a shadow and promoted only
    // when dds::ShadowGate passes it (min_cycles evaluations beside the active
    // policy, no non-finite output, within the divergence bounds); one that fails is
    // reported with the reason and never acts. shadow_first = false publishes directly.
    bool shadow_first = true;
    dds::ShadowCriteria shadow;
  } deploy;

  // Watch: what the deployed versions do live (beyond the paper; DDS only). The node
  // always follows each published version's live penalty on the observation topic
  // (live_tracker.hpp; summary "live").
  struct Live {
    // Live selection: with episodes > 0, when the active version has `episodes`
    // complete episodes and its mean penalty exceeds the best searched version's by
    // more than `margin` (relative), the better one is published again as a new version
    // ("reinstated"). Every version is judged so: before the search deploys the next
    // one, and after the search, the node waits (up to `wait_s` each time) until the
    // active version has run its `episodes`. Off by default: with the demo's handful of
    // episodes per version the comparison is decided by the start states, not the
    // policies (docs/notes/node.md).
    int episodes = 0;
    double margin = 0.05;
    double wait_s = 60.0;
    // Search until the goal holds (goal plants, record only): after the planned
    // rounds, go on with more rounds (the same swarm; FGPRL more runs) until the active
    // version's newest `until_success` complete live episodes all held the goal at the
    // end (LiveTracker: reached it and stayed), bounded by search.seconds (required).
    // The episodes keep running while the search does, so checking costs no wall time.
    // In the extra rounds a better candidate replaces the active version only once that
    // version's newest complete episode failed (one on a streak runs on). When
    // search.seconds runs out with the active version on a streak, that streak is
    // watched to its end (the goal or a failed episode, within wait_s) before the goal
    // is judged; nothing is searched then (live_goal.met_after_search_time).
    // 0: off (the planned rounds only).
    int until_success = 0;
  } live;
};

// One line of progress (also written to trainer.log).
using TrainerLog = std::function<void(const std::string&)>;

// Runs the whole node; returns summary.json's content.
nlohmann::json run_trainer(const TrainerNodeConfig& config, const TrainerLog& log);

// Asks a running trainer to stop after its current step (async-signal-safe).
void request_trainer_stop();

}  // namespace fuzzyrl::trainer
