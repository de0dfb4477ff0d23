#pragma once
// World models g~(s, a) -> (s', r) learned from a batch data set (paper section 2.1),
// and the model file.
//
// Cart-pole (paper 3.1, after Hein et al. 2017): four networks, one per state
// variable (or, the default, one joint network with four outputs: the same inputs
// and targets at a quarter of the rollout arithmetic), each predicting that variable's change over one control period from
// (sin theta, cos theta, theta_dot, rho, rho_dot, force) (sin/cos handle the angle's
// wrap; the predicted theta is wrapped to [-pi, pi]), plus one logistic network for
// the probability of being in the goal region after the step. The model's reward
// (CartpoleReward, recorded in the file's "options"):
//   exact (default): the plant's known reward rule on the predicted next state
//     (0 in the goal region |theta| < 0.5 and |rho| < 0.5, else -1);
//   goal_gated: p_goal * [predicted next state in the goal] - 1;
//   goal_network (the paper's choice): p_goal - 1.
// Exact is the default because the goal network can be exploited by policy search
// (it assigns high probability to states the data never visits; see
// docs/notes/trainer.md). With "support" recorded (training does: the training
// data's ranges of theta_dot, rho, rho_dot widened by a margin), mode "absorb" (the
// default) makes a state outside that box a failed rollout (it stays put with reward
// -1), and mode "clip" (files without a mode) clips predictions into the box.
//
// IB (paper 3.2): the model state is the policy's 180-value window (index 6k + j,
// j in v, g, h, p, c, f, lag k = 0..29). v, g, h follow the benchmark's exact rules
// (plants/ib/ib_steering.hpp), p is held, and two networks predict c and f of the
// next step from exact functions of the window and the action (trainer/model/ib_model.hpp:
// layouts "features", the default, and the older "window" of 186 inputs).
// Reward -c - 3f. A window network, not a recurrent one: see docs/notes/ib_model.md.
//
// Model file: JSON {"format": "fuzzyrl.world_model", "format_version": 1, "plant",
// "networks": {...}, "training": {...}, optional "options": {...}}; read back
// bit-exactly. "options" (cart-pole: {"reward": "exact"|"goal_gated"|"goal_network",
// "support": {"lo": [4], "hi": [4], "mode": "absorb"|"clip"}}) is optional: a file without it (written before
// it existed) loads with reward "exact" and no clipping; readers that predate it
// ignore it.
//
// Thread contract: a WorldModel is immutable after construction and shared by any
// number of threads; a ModelWorkspace belongs to one thread. step() is the hot path:
// it never allocates and never throws (n <= the workspace capacity is the caller's
// precondition). Training, loading and evaluation allocate and throw.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "trainer/model/mlp.hpp"

namespace fuzzyrl::trainer {

inline constexpr const char* kModelFormat = "fuzzyrl.world_model";
inline constexpr int kModelFormatVersion = 1;

// Cart-pole model reward (see above).
enum class CartpoleReward { kExact, kGoalGated, kGoalNetwork };
const char* cartpole_reward_name(CartpoleReward r);
// Throws std::runtime_error for an unknown name.
CartpoleReward cartpole_reward_from_name(const std::string& name);

// Scratch of one thread's batched model steps.
class ModelWorkspace {
 public:
  virtual ~ModelWorkspace() = default;
  virtual int capacity() const = 0;
};

class WorldModel {
 public:
  virtual ~WorldModel() = default;
  virtual const std::string& plant() const = 0;
  // The model state is the policy's input vector (PlantSpec inputs, in order):
  // cart-pole 4 (theta, theta_dot, rho, rho_dot), IB 180 (the window).
  virtual std::size_t state_size() const = 0;
  virtual std::size_t action_size() const = 0;
  // Names of the learned quantities (eval reports one entry each).
  virtual std::vector<std::string> predicted() const = 0;

  virtual std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const = 0;
  // n states (row-major n x state_size) and actions (n x action_size) -> next states
  // and rewards. `next` must not alias `states`. Real-time safe.
  virtual void step(ModelWorkspace& ws, int n, const double* states, const double* actions,
                    double* next, double* rewards) const = 0;
  // The paper's cart-pole success: the state is in the goal region. IB: always false.
  virtual bool in_goal(const double* state) const = 0;
  // Whether the state has left the data the model was trained on and is absorbed there
  // (a failed rollout that stays put; models that clip or have no support: never).
  virtual bool absorbed(const double* /*state*/) const { return false; }
  // Floating-point operations of one step of one state (network products only).
  virtual double flops_per_step() const = 0;

  // The fitness engine's fast path (cart-pole models): the same step on n rollouts
  // held variable-major and stepped in place: state variable v of rollout i at
  // vars[v][i], action j at actions[j][i]. absorbed[i] becomes 1 when rollout i is
  // absorbed at the data's edge after the step (see absorbed()), else 0. step() is
  // this step on a transposed copy, so both give the same values bit for bit, and
  // each rollout's values depend on that rollout alone, never on n or on the other
  // rollouts. Real-time safe. Models without it return false from has_column_step().
  // A window model (the IB: its state is the last 30 observations, lag-major) writes
  // the new observation into the arrays of the oldest lag, vars[state_size -
  // column_shift() ..], and the caller rotates its array of pointers right by
  // column_shift() so they become lag 0 (no copying of the window). 0: stepped in place.
  virtual bool has_column_step() const { return false; }
  virtual std::size_t column_shift() const { return 0; }
  // A model may keep more per rollout than the state (values derived from it, kept so
  // a step need not recompute them): column_state_size() arrays in all, state variable
  // v in array column_of(v), and init_columns() fills the others from the state once
  // per rollout. Defaults: the state alone, in order.
  virtual std::size_t column_state_size() const { return state_size(); }
  virtual std::size_t column_of(std::size_t v) const { return v; }
  virtual void init_columns(int /*n*/, double* const* /*vars*/) const {}
  virtual void step_columns(ModelWorkspace& /*ws*/, int /*n*/, double* const* /*vars*/,
                            const double* const* /*actions*/, double* /*rewards*/,
                            unsigned char* /*absorbed*/) const {}

  // The "networks" object of the model file.
  virtual nlohmann::json networks_json() const = 0;
  // The optional "options" object of the model file (null: none).
  virtual nlohmann::json options_json() const { return nullptr; }
  // Free provenance/training record kept in the file ("training").
  nlohmann::json training = nlohmann::json::object();
};

// ---------------------------------------------------------------------------
// Data sets as the models read them.
// ---------------------------------------------------------------------------

// Refuses a data set that is for another plant, lacks a needed column, holds a NaN
// or inf in one, has fewer than `min_rows` rows or fewer than 2 trajectories, or
// whose traj/step columns are not ordered (step +1 within a trajectory). The
// message names `where` (the file), the column or line and the reason.
void check_dataset(const plants::Dataset& data, const std::string& plant, const std::string& where,
                   std::size_t min_rows = 50);

// Row ranges [begin, end) of the trajectories, in file order.
struct TrajectoryRange {
  std::size_t begin;
  std::size_t end;
};
std::vector<TrajectoryRange> trajectories(const plants::Dataset& data);

// IB: the 180-value window of `row` (lag k from row - k of the same trajectory; lags
// before the trajectory's first row repeat it, as the Gym wrapper pads).
void ib_window(const plants::Dataset& data, std::size_t row, std::size_t traj_begin, double* out);

// The model state of a data-set row: cart-pole its 4 state columns, IB its window.
void model_state_of_row(const std::string& plant, const plants::Dataset& data, std::size_t row,
                        std::size_t traj_begin, double* out);

// ---------------------------------------------------------------------------
// Training, files, evaluation.
// ---------------------------------------------------------------------------
struct ModelTrainConfig {
  std::uint64_t seed = 1;
  double validation_fraction = 0.15;  // share of trajectories held out
  TrainConfig net;                    // hidden widths, epochs, batch, step size
  int threads = 0;                    // networks trained in parallel; 0 => all cores
  // Cart-pole: the model's reward, and the support margin (share of each state
  // variable's data range added on both sides; < 0 => no clipping).
  CartpoleReward cartpole_reward = CartpoleReward::kExact;
  double support_margin = 0.1;
  // Cart-pole: one joint network for the four state changes (file key d_state)
  // instead of the paper's four one-output networks (d_theta .. d_rho_dot).
  bool cartpole_joint = true;
  // IB (trainer/model/ib_model.hpp): the network inputs ("features" or the legacy
  // "window"), the number of c/f feedback lags of "features", and the rounds of
  // rollout augmentation (f refitted with rows whose window holds the model's own
  // c and f). Defaults chosen in docs/notes/ib_model.md.
  std::string ib_inputs = "features";
  int ib_lags = 10;
  int ib_rollout_rounds = 0;
};

// Whether the plant has a world model: the cart-pole's and the IB's own, or the
// generic state model of a goal plant whose observation is its whole state (the
// mountain car). The models are registered by plant in world_model.cpp.
bool has_world_model(const std::string& plant);

// The defaults `fuzzyrl model train` uses (cart-pole ~1 min, IB a few minutes on 2 cores).
// Throws std::runtime_error for a plant without a world model.
ModelTrainConfig default_train_config(const std::string& plant);

// Trains the plant's model. `progress(message)` gets one line per finished network
// and periodic epoch lines. Throws std::runtime_error for bad data (check_dataset).
std::unique_ptr<WorldModel> train_world_model(const plants::Dataset& data, const std::string& where,
                                              const ModelTrainConfig& config,
                                              const std::function<void(const std::string&)>& progress = {});

std::string world_model_to_json(const WorldModel& model);
void save_world_model(const WorldModel& model, const std::string& path);
// Throws std::runtime_error "WHERE: field: reason" for a malformed, truncated, other
// format/version file, or one for another plant than `expected_plant` (if not empty).
std::unique_ptr<WorldModel> parse_world_model(const std::string& text, const std::string& where,
                                              const std::string& expected_plant = "");
std::unique_ptr<WorldModel> load_world_model(const std::string& path, const std::string& expected_plant = "");

// A copy of a cart-pole model with another reward (networks and support unchanged).
// Throws std::runtime_error for a model of another plant.
std::unique_ptr<WorldModel> with_cartpole_reward(const WorldModel& model, CartpoleReward reward);

// Per predicted quantity: one-step RMSE on the held-out trajectories (those the
// model file recorded when the data set is the one it was trained on, else all)
// and the open-loop error over K steps under the recorded actions (K = 50
// cart-pole, 100 IB): RMSE over all k <= K and at k = K.
nlohmann::json evaluate_world_model(const WorldModel& model, const plants::Dataset& data, int horizon = 0);

// A fingerprint of a data set's values (to recognise the training set).
std::uint64_t dataset_fingerprint(const plants::Dataset& data);

}  // namespace fuzzyrl::trainer
