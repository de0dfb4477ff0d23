#pragma once
// The fitness of the paper's equations (1) and (2):
//   F(pi) = (1/|S|) sum_{s in S} sum_{k=0}^{T-1} gamma^k r_k,
// by Monte Carlo rollouts from a fixed set S of start states, through a world model
// (F~) or through the real plant library (F).
//
// Paper defaults (gamma = 0 / horizon = 0 select them): cart-pole T = 500,
// gamma = 0.994; IB T = 100, gamma = 0.97.
// Start states: cart-pole theta ~ U[-pi, pi], theta_dot = 0, rho ~ U[-0.5, 0.5],
// rho_dot = 0, drawn from two fixed streams derived from `seed` ("train" and "test"
// sets are different). IB: rows of the data set with a full 30-step history, a
// seeded shuffle of them; train is the first n_states, test the next n_states, so
// the two never share a row. The real IB restarts from the row's full_* state
// (Plant::set_full_state) with a noise seed derived from (seed, state index), the
// same for every policy (common random numbers make policies comparable).
// Cart-pole success: in the goal region (|theta| < 0.5, |rho| < 0.5) at the end of
// the horizon; the IB has no success criterion (success_rate 0).
//
// Batching and threads. The model engine runs every (policy, start state) rollout of
// one evaluate() as a column of one flat range (WorldModel::step_columns): a task steps
// up to 1,024 columns (with floors: whole policies) through the horizon, each step the
// policies' evaluate_columns and one model step over all of the task's columns in
// register tiles; absorbed and pruned rollouts leave the range (their rest is known)
// and the rest is compacted. Workspaces are allocated when the engine is built (the
// rollout loop does not allocate). Tasks run on a thread pool of `threads` threads. A
// policy's F depends only on the policy and the setup, bit for bit, not on the thread
// count or the other policies in the batch. The real-plant engine runs one task per
// (policy, start state).
//
// Thread contract: an engine is used by one thread at a time (evaluate() uses the
// engine's own pool internally). Construction loads files and throws
// std::runtime_error / std::invalid_argument naming the problem.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {

struct FitnessResult {
  double fitness = 0;
  double success_rate = 0;
  // Stopped early below its floor (see FitnessEngine::evaluate): fitness is -inf and
  // success_rate 0, the rollouts were not finished.
  bool pruned = false;
};

// Which start states a figure is computed on: the search's ("train") or the
// disjoint set of the checks on the real plant ("test"), both drawn from one seed.
enum class StateSet { kTrain, kTest };
// "train" / "test"; throws std::invalid_argument naming anything else.
StateSet parse_state_set(const std::string& name);
const char* state_set_name(StateSet set);

// The IB's start states (FitnessSetup::ib_starts).
enum class IbStarts { kWindow, kReset, kMixed, kLive };
// "window" / "reset" / "mixed" / "live"; throws std::invalid_argument naming anything else.
IbStarts parse_ib_starts(const std::string& name);
const char* ib_starts_name(IbStarts starts);

struct FitnessSetup {
  std::string plant;            // a plant of the registry (plants/registry.hpp)
  std::string model_path;       // world model file; empty => real plant
  bool real = false;            // true: the real plant library (model_path ignored)
  std::string data_path;        // IB: start states (and their full state for --real)
  // The data set already in memory (optional): used in place of reading data_path,
  // which then only names it in messages (the MPI ranks receive the file's rows).
  std::shared_ptr<const plants::Dataset> data;
  StateSet states = StateSet::kTrain;
  // IB start rows: "window" (the paper's: rows with a full 30-step history), "reset"
  // (the first row of each trajectory: the benchmark's reset state, its window padded
  // with it exactly as the controller pads a new episode), "mixed" (half each,
  // the reset half first), or "live" (no data set needed: the benchmark's own reset
  // at setpoint ib_setpoint, n seeded draws, where a live episode starts). The data's
  // trajectories cover the paper's ten setpoints; a live plant runs one, and
  // "window" never shows the search a reset state at all.
  IbStarts ib_starts = IbStarts::kWindow;
  double ib_setpoint = 50;      // IB "live" starts: the live plant's setpoint p
  int horizon = 0;              // 0 => paper default
  double gamma = 0;             // 0 => paper default
  int n_states = 100;
  std::uint64_t seed = 1;
  int threads = 0;              // 0 => all cores
  // Beyond the paper (goal plants only, plants::PlantInfo::has_goal; 0, the default, is the paper's F): subtracted
  // once from the return of every rollout that does not end in the goal. Discounting
  // makes a late fall nearly free in F (gamma^250 = 0.22); this prices not holding.
  double failure_penalty = 0;
  // Beyond the paper (plants with a pole tip: the cart-pole; 0, the default, is the paper's F): every step
  // outside the goal also costs goal_shaping * (1 - exp(-d^2 / 2)) discounted, with d
  // the distance of the pole's tip (length 1 m) from where it is upright over the
  // track's centre. The paper's reward is -1 outside the goal whatever the state, so a
  // start from which a policy never reaches the goal scores the same whatever it does
  // there: a plateau the search cannot climb. The tip distance gives it a slope.
  double goal_shaping = 0;
};

class FitnessEngine {
 public:
  virtual ~FitnessEngine() = default;
  virtual const policy::PlantSpec& spec() const = 0;
  // out[i] = F(policies[i]). Every policy must be compiled for spec().
  //
  // floors (optional: empty, or one value per policy): the engine may stop policy i's
  // rollouts as soon as it is certain that F(policies[i]) <= floors[i], and report it
  // pruned (FitnessResult::pruned, fitness -inf). A particle swarm passes each
  // particle's personal best: a position that cannot beat it changes nothing in the
  // swarm, so its exact F is never needed and the search moves the same, bit for bit.
  // Certain because every reward of a goal plant's model is 0 or -1 (the returns only
  // fall as a rollout goes on; failure_penalty and goal_shaping only subtract), and a
  // rollout absorbed at the data's edge costs a known amount from there to the end.
  // Only the model engine of a goal plant (cart-pole, mountain car) prunes; the IB
  // model and the real engines score every policy in full.
  virtual void evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                        std::span<const double> floors) = 0;
  void evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out) {
    evaluate(policies, out, {});
  }
  // Policy evaluations of F so far (one per policy per evaluate(), pruned or not).
  virtual std::uint64_t evaluations() const = 0;
  // Of those, the ones stopped early below their floor.
  virtual std::uint64_t pruned_evaluations() const { return 0; }
  // Model (or plant) steps of single rollouts actually taken so far: what the work
  // was, with the steps absorbed and pruned rollouts skipped left out.
  virtual std::uint64_t model_steps() const = 0;
  // The rollouts of the last evaluate(), policy-major (policy i, start state s at
  // i * n_states + s): the paper's discounted return (failure_penalty and goal_shaping
  // not counted) and whether the rollout ended in the goal (cart-pole; 0 on the IB).
  // A pruned policy's rollouts hold where they stopped (a partial return, success 0).
  virtual std::span<const double> rollout_returns() const = 0;
  virtual std::span<const unsigned char> rollout_success() const = 0;
};

std::unique_ptr<FitnessEngine> make_fitness_engine(const FitnessSetup& setup);

// Extra knobs and figures of an engine (what make_fitness_engine() resolved).
struct ResolvedSetup {
  int horizon = 0;
  double gamma = 0;
  int n_states = 0;
  int threads = 0;
  double failure_penalty = 0;
  double goal_shaping = 0;
};
ResolvedSetup resolve(const FitnessSetup& setup);

// The same with a model already in memory (tests, benchmarks, experiments that
// train and evaluate in one process); setup.model_path and setup.real are ignored.
std::unique_ptr<FitnessEngine> make_model_fitness_engine(const FitnessSetup& setup,
                                                         std::shared_ptr<const WorldModel> model);

// ---------------------------------------------------------------------------
// Start states
// ---------------------------------------------------------------------------
// A plant whose rollouts start from its own distribution (plants::StartStates::
// kPlantReset, e.g. the cart-pole): n x full_state_size(), row-major, drawn by its
// registry entry. Throws std::invalid_argument for a plant that starts from data rows.
std::vector<double> reset_start_states(const std::string& plant, int n, std::uint64_t seed, bool test);

// IB: the chosen data-set rows (n for "train" or "test", see above); `starts` is
// FitnessSetup::ib_starts. Throws std::runtime_error when the data set has too few
// rows of the kind for disjoint train and test sets, std::invalid_argument for "live"
// (the plant's own resets, no rows).
std::vector<std::size_t> ib_start_rows(const plants::Dataset& data, int n, std::uint64_t seed, bool test,
                                       IbStarts starts = IbStarts::kWindow);

// IB "live" start states: n resets of the benchmark at `setpoint` (Plant::reset with
// seeds[i], train and test from two streams of `seed`), each as the model's window
// (its first observation at every lag) and as the full state the real IB restarts from.
struct IbLiveStarts {
  std::vector<double> windows;  // n x 180
  std::vector<double> full;     // n x full_size
  std::vector<std::uint64_t> seeds;
  std::size_t full_size = 0;
};
IbLiveStarts ib_live_starts(double setpoint, int n, std::uint64_t seed, bool test);

// ---------------------------------------------------------------------------
// PSO-P: open-loop action sequences on the model, no policy.
// ---------------------------------------------------------------------------
// From one start state (model state layout: cart-pole 4 values, IB the 180-value
// window; model_state_of_row() builds it from a data-set row), rolls out n action
// sequences at once through the model and writes each one's discounted return
// sum_{k<horizon} gamma^k r_k into returns[i].
//   actions: n x horizon x action_size, row-major (sequence i, step k, action j at
//            (i * horizon + k) * action_size + j), in the plant's action units.
// Construct once (it allocates its workspace for up to max_sequences), then call
// evaluate() as often as needed: evaluate() does not allocate. One thread per
// evaluator; the model may be shared.
class ActionSequenceEvaluator {
 public:
  ActionSequenceEvaluator(std::shared_ptr<const WorldModel> model, int max_sequences, int horizon, double gamma);
  int horizon() const { return horizon_; }
  std::size_t action_size() const { return model_->action_size(); }
  // Throws std::invalid_argument on wrong sizes (checked before any work).
  void evaluate(std::span<const double> start_state, std::span<const double> actions, std::span<double> returns);

 private:
  std::shared_ptr<const WorldModel> model_;
  int capacity_;
  int horizon_;
  double gamma_;
  std::unique_ptr<ModelWorkspace> ws_;
  std::vector<double> cur_, next_, act_, reward_;
};

// One-shot form of ActionSequenceEvaluator (allocates).
void rollout_action_sequences(std::shared_ptr<const WorldModel> model, std::span<const double> start_state, int n,
                              int horizon, double gamma, std::span<const double> actions, std::span<double> returns);

}  // namespace fuzzyrl::trainer
