// World models: data-set checks, the cart-pole, IB and state models, training, files,
// eval.
#include "trainer/model/world_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "plants/registry.hpp"
#include "rt_controller/policy/bounded_json.hpp"
#include "rt_controller/policy/input_file.hpp"
#include "trainer/model/cartpole_equations.hpp"
#include "trainer/model/ib_model.hpp"
#include "trainer/model/simd.hpp"
#include "trainer/model/tile_mlp.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kIbHistory = 30;
constexpr int kIbObs = 6;  // v, g, h, p, c, f
constexpr int kCartInputs = 6;                    // sin, cos, theta_dot, rho, rho_dot, force
constexpr double kMaxForce = 30.0;
constexpr double kGoal = 0.5;

const std::array<const char*, 4> kCartState{"theta", "theta_dot", "rho", "rho_dot"};
const std::array<const char*, 6> kIbObsNames{"v", "g", "h", "p", "c", "f"};

double wrap(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// The columns a model reads: the plant's observations, actions, next observations and
// the reward.
std::vector<std::string> required_columns(const std::string& plant) {
  const plants::PlantInfo* info = plants::find_plant_info(plant);
  if (info == nullptr) throw std::runtime_error("unknown plant '" + plant + "' (known: " + plants::known_plant_names() + ")");
  const plants::Plant& p = plants::shared_plant(plant);
  std::vector<std::string> cols{"traj", "step"};
  for (const std::string& s : p.observation_names()) cols.push_back(s);
  for (const std::string& a : p.action_names()) cols.push_back(a);
  for (const std::string& s : p.observation_names()) cols.push_back("next_" + s);
  cols.emplace_back("reward");
  return cols;
}

int col(const plants::Dataset& d, const std::string& name) {
  const int c = d.column(name);
  if (c < 0) throw std::runtime_error("data set has no column '" + name + "'");
  return c;
}

// Trajectory indices held out for validation: a seeded shuffle, at least one.
std::vector<int> held_out_trajectories(std::size_t count, double fraction, std::uint64_t seed) {
  std::vector<int> ids(count);
  for (std::size_t i = 0; i < count; ++i) ids[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed * 0x2545F4914F6CDD1DULL + 7);
  std::shuffle(ids.begin(), ids.end(), rng);
  const auto n_val = std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(fraction * static_cast<double>(count))), 1, count - 1);
  ids.resize(n_val);
  std::sort(ids.begin(), ids.end());
  return ids;
}

// ---------------------------------------------------------------------------
// Cart-pole
// ---------------------------------------------------------------------------
class CartpoleWorkspace final : public ModelWorkspace {
 public:
  CartpoleWorkspace(int capacity, std::size_t net_scratch, std::size_t delta_rows)
      : capacity_(capacity),
        columns(5 * static_cast<std::size_t>(capacity)),
        absorbed(static_cast<std::size_t>(capacity)),
        in(kCartInputs * kTile),
        scratch(net_scratch),
        deltas(delta_rows * kTile),
        goal(kTile) {}
  int capacity() const override { return capacity_; }
  static constexpr int kTile = TileNetwork::kTile;
  int capacity_;
  // step(): the states and actions transposed (4 variables, then the force).
  std::vector<double> columns;
  std::vector<unsigned char> absorbed;
  // One tile: the network inputs, the networks' scratch, their outputs.
  std::vector<float> in;
  std::vector<float> scratch;
  std::vector<float> deltas;  // the four changes (joint: one network's rows; else one row each)
  std::vector<float> goal;
};

// The data support of the model state: the box the training data covers (widened by
// a margin). What a step does at its edge (`absorb`):
//   true (the default for models trained now): a state outside the box is a failed
//     rollout: it stays where it is with reward -1 for the rest of the horizon, and a
//     prediction that leaves the box is not clipped (so it is absorbed next step).
//     The networks are not trusted where they have seen no data, and a policy search
//     cannot profit from what they predict there.
//   false (files written before "mode" existed): predictions are clipped into the box.
//     Measured in the demo (docs/notes/trainer.md): on narrow live-recorded data the
//     clip itself is exploited (a clamped cart velocity is a speed limiter the real
//     cart does not have): F~ -50.6 vs F -129.5 with clipping, -127.5 without.
struct CartSupport {
  bool clip = false;    // a box is recorded
  bool absorb = false;  // its edge absorbs (else clips)
  std::array<double, 4> lo{};
  std::array<double, 4> hi{};
  bool inside(const double* s) const {
    for (std::size_t k = 1; k < 4; ++k) {
      if (!(s[k] >= lo[k] && s[k] <= hi[k])) return false;
    }
    return true;
  }
};

// The state-change networks come in one of two layouts: four networks of one output
// each (the paper's, file keys d_theta .. d_rho_dot), or one "joint" network with the
// four changes as its outputs (file key d_state). The joint one shares its hidden
// layers between the four variables, so a step costs about a quarter of the
// arithmetic at the same width; it is the default (docs/notes/trainer.md).
class CartpoleModel final : public WorldModel {
 public:
  using Support = CartSupport;

  CartpoleModel(std::vector<Network> deltas, Network goal, CartpoleReward reward = CartpoleReward::kExact,
                Support support = {})
      : nets_(std::move(deltas)), goal_(std::move(goal)), reward_(reward), support_(support) {
    if (nets_.size() == 1) {
      check_shape(nets_[0], OutputKind::kLinear, "d_state", 4);
    } else if (nets_.size() == 4) {
      for (std::size_t i = 0; i < 4; ++i) check_shape(nets_[i], OutputKind::kLinear, std::string("d_") + kCartState[i], 1);
    } else {
      throw std::runtime_error("cart-pole model needs 1 joint or 4 state-change networks, got " + std::to_string(nets_.size()));
    }
    check_shape(goal_, OutputKind::kLogistic, "goal", 1);
    for (const Network& net : nets_) {
      tiles_.emplace_back(FusedNetwork(net));
      scratch_ = std::max(scratch_, tiles_.back().scratch_floats());
    }
    tile_goal_ = TileNetwork(FusedNetwork(goal_));
    scratch_ = std::max(scratch_, tile_goal_.scratch_floats());
  }

  const std::string& plant() const override { return plant_; }
  std::size_t state_size() const override { return 4; }
  std::size_t action_size() const override { return 1; }
  std::vector<std::string> predicted() const override { return {"theta", "theta_dot", "rho", "rho_dot", "goal"}; }
  bool joint() const { return nets_.size() == 1; }

  std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const override {
    return std::make_unique<CartpoleWorkspace>(capacity, scratch_, 4);
  }

  // Transposes into the workspace's columns and takes the column step.
  void step(ModelWorkspace& base, int n, const double* states, const double* actions, double* next,
            double* rewards) const override {
    auto& ws = static_cast<CartpoleWorkspace&>(base);
    const auto cap = static_cast<std::size_t>(ws.capacity());
    double* vars[4];
    for (std::size_t v = 0; v < 4; ++v) vars[v] = ws.columns.data() + v * cap;
    const double* force = ws.columns.data() + 4 * cap;
    for (int i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < 4; ++v) vars[v][i] = states[4 * i + static_cast<int>(v)];
      ws.columns[4 * cap + static_cast<std::size_t>(i)] = actions[i];
    }
    step_columns(ws, n, vars, &force, rewards, ws.absorbed.data());
    for (int i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < 4; ++v) next[4 * i + static_cast<int>(v)] = vars[v][i];
    }
  }

  bool has_column_step() const override { return true; }

  // Tile by tile: the inputs (sin and cos of theta, the velocities and position, the
  // clamped force) as floats, the networks on the tile, then the state update and
  // reward in double. A partial last tile is padded with zeros, so every rollout takes
  // the same instructions wherever it sits.
  void step_columns(ModelWorkspace& base, int n, double* const* vars, const double* const* actions, double* rewards,
                    unsigned char* absorbed) const override {
    auto& ws = static_cast<CartpoleWorkspace&>(base);
    constexpr int kTile = CartpoleWorkspace::kTile;
    const bool need_goal = reward_ != CartpoleReward::kExact;  // the exact reward needs no goal network
    using simd::vd;
    using simd::vm;
    constexpr int kD = simd::kLanesD;
    const bool absorb = support_.clip && support_.absorb;
    const bool clip = support_.clip && !support_.absorb;
    // The support box on theta_dot, rho, rho_dot (theta wraps), as lane masks.
    const vd lo1 = simd::splat_d(support_.lo[1]), hi1 = simd::splat_d(support_.hi[1]);
    const vd lo2 = simd::splat_d(support_.lo[2]), hi2 = simd::splat_d(support_.hi[2]);
    const vd lo3 = simd::splat_d(support_.lo[3]), hi3 = simd::splat_d(support_.hi[3]);
    auto in_box = [&](vd v, vd x, vd xv) -> vm {
      return (v >= lo1) & (v <= hi1) & (x >= lo2) & (x <= hi2) & (xv >= lo3) & (xv <= hi3);
    };
    const vm none = vm{} == 1;  // all lanes false
    const vm absorb_mask = absorb ? ~none : none;
    for (int i0 = 0; i0 < n; i0 += kTile) {
      const int m = std::min(kTile, n - i0);
      // A full tile is read and written where it is; a partial one through a padded copy.
      alignas(64) double pad[4][kTile];
      alignas(64) double pad_force[kTile];
      const double* s[4];
      const double* force = actions[0] + i0;
      for (int v = 0; v < 4; ++v) s[v] = vars[v] + i0;
      if (m < kTile) {
        for (int v = 0; v < 4; ++v) {
          std::copy_n(vars[v] + i0, m, pad[v]);
          std::fill(pad[v] + m, pad[v] + kTile, 0.0);
          s[v] = pad[v];
        }
        std::copy_n(actions[0] + i0, m, pad_force);
        std::fill(pad_force + m, pad_force + kTile, 0.0);
        force = pad_force;
      }
      // Inputs: sin and cos of theta, the velocities and position, the clamped force.
      float* in = ws.in.data();
      alignas(64) double theta[kTile];
      for (int j = 0; j < kTile; ++j) {
        // Into [-pi, pi] (the model's own states already are).
        const double a = s[0][j];
        theta[j] = a >= -kPi && a <= kPi ? a : wrap(a);
      }
      const vd max_force = simd::splat_d(kMaxForce);
      for (int h = 0; h < kTile; h += kD) {
        simd::store_narrow(in + 2 * kTile + h, simd::load_d(s[1] + h));
        simd::store_narrow(in + 3 * kTile + h, simd::load_d(s[2] + h));
        simd::store_narrow(in + 4 * kTile + h, simd::load_d(s[3] + h));
        const vd f = simd::load_d(force + h);
        // NaN passes through as the plant's clamp would not make it finite either.
        simd::store_narrow(in + 5 * kTile + h, f > max_force ? max_force : (f < -max_force ? -max_force : f));
        simd::store_narrow(in + h, simd::load_d(theta + h));  // the angle, for sincos below
      }
      for (int h = 0; h < kTile; h += simd::kLanes) {
        simd::vf sn;
        simd::vf cs;
        simd::sincos_f(simd::load(in + h), sn, cs);
        simd::store(in + h, sn);
        simd::store(in + kTile + h, cs);
      }
      if (joint()) {
        tiles_[0].forward_tile(in, ws.scratch.data(), ws.deltas.data());
      } else {
        for (std::size_t k = 0; k < 4; ++k) tiles_[k].forward_tile(in, ws.scratch.data(), ws.deltas.data() + k * kTile);
      }
      if (need_goal) tile_goal_.forward_tile(in, ws.scratch.data(), ws.goal.data());
      // The update in lane vectors (selects, no branches); only valid lanes are stored.
      const float* d = ws.deltas.data();
      alignas(64) double pad_o[4][kTile];
      alignas(64) double pad_reward[kTile];
      alignas(64) long long out_absorbed[kTile];
      double* o[4];
      double* reward = m < kTile ? pad_reward : rewards + i0;
      for (int v = 0; v < 4; ++v) o[v] = m < kTile ? pad_o[v] : vars[v] + i0;
      for (int h = 0; h < kTile; h += kD) {
        const vd s0 = simd::load_d(s[0] + h), s1 = simd::load_d(s[1] + h);
        const vd s2 = simd::load_d(s[2] + h), s3 = simd::load_d(s[3] + h);
        // Left the data earlier: absorbed, stays put, never in the goal again.
        const vm stuck = absorb_mask & ~in_box(s1, s2, s3);
        vd a = s0 + simd::load_widen(d + h);
        a = a >= kPi ? a - 2.0 * kPi : a;
        a = a < -kPi ? a + 2.0 * kPi : a;
        vd v = s1 + simd::load_widen(d + kTile + h);
        vd x = s2 + simd::load_widen(d + 2 * kTile + h);
        vd xv = s3 + simd::load_widen(d + 3 * kTile + h);
        if (clip) {
          // theta wraps (the data covers the whole circle); the others stay in support.
          v = v < lo1 ? lo1 : (v > hi1 ? hi1 : v);
          x = x < lo2 ? lo2 : (x > hi2 ? hi2 : x);
          xv = xv < lo3 ? lo3 : (xv > hi3 ? hi3 : xv);
        }
        const vd o0 = stuck ? s0 : a, o1 = stuck ? s1 : v, o2 = stuck ? s2 : x, o3 = stuck ? s3 : xv;
        simd::store_d(o[0] + h, o0);
        simd::store_d(o[1] + h, o1);
        simd::store_d(o[2] + h, o2);
        simd::store_d(o[3] + h, o3);
        const vm inside = (simd::abs_d(o0) < kGoal) & (simd::abs_d(o2) < kGoal);
        const vd gain = inside ? simd::splat_d(1.0) : simd::splat_d(0.0);
        vd r = gain - 1.0;
        if (need_goal) {
          const vd p_goal = simd::load_widen(ws.goal.data() + h);
          r = reward_ == CartpoleReward::kGoalGated ? gain * p_goal - 1.0 : p_goal - 1.0;
        }
        simd::store_d(reward + h, stuck ? simd::splat_d(-1.0) : r);
        const vm left = absorb_mask & ~in_box(o1, o2, o3);
        std::memcpy(out_absorbed + h, &left, sizeof left);
      }
      for (int j = 0; j < m; ++j) {
        // An angle more than a turn outside [-pi, pi]: only from a start state given so.
        if (!(o[0][j] >= -kPi && o[0][j] < kPi)) o[0][j] = wrap(o[0][j]);
      }
      if (m < kTile) {
        for (int v = 0; v < 4; ++v) std::copy_n(o[v], m, vars[v] + i0);
        std::copy_n(reward, m, rewards + i0);
      }
      for (int j = 0; j < m; ++j) absorbed[i0 + j] = out_absorbed[j] != 0 ? 1 : 0;
    }
  }

  bool in_goal(const double* state) const override {
    return std::abs(state[0]) < kGoal && std::abs(state[2]) < kGoal;
  }
  bool absorbed(const double* state) const override { return absorbed_state(state); }

  double flops_per_step() const override {
    double f = reward_ != CartpoleReward::kExact ? tile_goal_.flops_per_sample() : 0.0;
    for (const TileNetwork& net : tiles_) f += net.flops_per_sample();
    return f;
  }

  nlohmann::json networks_json() const override {
    nlohmann::json j;
    if (joint()) {
      j["d_state"] = network_to_json(nets_[0]);
    } else {
      for (std::size_t i = 0; i < 4; ++i) j[std::string("d_") + kCartState[i]] = network_to_json(nets_[i]);
    }
    j["goal"] = network_to_json(goal_);
    return j;
  }

  nlohmann::json options_json() const override {
    nlohmann::json j{{"reward", cartpole_reward_name(reward_)}};
    if (support_.clip) {
      j["support"] = {{"lo", support_.lo}, {"hi", support_.hi}, {"mode", support_.absorb ? "absorb" : "clip"}};
    }
    return j;
  }

  std::unique_ptr<CartpoleModel> with_reward(CartpoleReward reward) const {
    auto m = std::make_unique<CartpoleModel>(nets_, goal_, reward, support_);
    m->training = training;
    return m;
  }

  static void check_shape(const Network& net, OutputKind kind, const std::string& name, int outputs) {
    if (net.inputs() != kCartInputs || net.outputs() != outputs || net.output != kind) {
      throw std::runtime_error("network '" + name + "' must map " + std::to_string(kCartInputs) + " inputs to " +
                               std::to_string(outputs) + " " + (kind == OutputKind::kLinear ? "linear" : "logistic") +
                               (outputs == 1 ? " output" : " outputs"));
    }
  }

 private:
  std::string plant_ = "cartpole";
  std::vector<Network> nets_;
  Network goal_;
  bool absorbed_state(const double* state) const { return support_.clip && support_.absorb && !support_.inside(state); }

  std::vector<TileNetwork> tiles_;
  TileNetwork tile_goal_;
  CartpoleReward reward_;
  Support support_;
  std::size_t scratch_ = 0;  // floats of tile scratch the widest network needs
};

// ---------------------------------------------------------------------------
// The state model: plants whose observation is the whole state (the mountain car)
// ---------------------------------------------------------------------------
// One network maps (state, clamped action) to the change of every state variable
// over one step (file key d_state); the predicted state is clipped into the plant's
// observation ranges (for the mountain car its physical limits, which the real plant
// clips to as well, so the clip is no speed limit the plant lacks), and the reward is
// the plant's own goal rule on it (plants::PlantInfo::in_goal): 0 in the goal, else -1.
class StateWorkspace final : public ModelWorkspace {
 public:
  StateWorkspace(int capacity, std::size_t variables, std::size_t inputs, std::size_t net_scratch)
      : capacity_(capacity),
        columns(inputs * static_cast<std::size_t>(capacity)),
        absorbed(static_cast<std::size_t>(capacity)),
        in(inputs * kTile),
        scratch(net_scratch),
        deltas(variables * kTile),
        row(variables) {}
  int capacity() const override { return capacity_; }
  static constexpr int kTile = TileNetwork::kTile;
  int capacity_;
  std::vector<double> columns;  // step(): the states and actions transposed
  std::vector<unsigned char> absorbed;
  std::vector<float> in, scratch, deltas;
  std::vector<double> row;  // one predicted state, for the goal rule
};

class StateModel final : public WorldModel {
 public:
  StateModel(const std::string& plant, Network net) : plant_(plant), net_(std::move(net)) {
    const plants::PlantInfo& info = plants::plant_info(plant);
    in_goal_ = info.in_goal;
    const plants::Plant& p = plants::shared_plant(plant);
    ss_ = p.observation_names().size();
    as_ = p.action_names().size();
    for (const plants::Range& r : p.observation_ranges()) {
      lo_.push_back(r.low);
      hi_.push_back(r.high);
    }
    for (const plants::Range& r : p.action_ranges()) {
      act_lo_.push_back(r.low);
      act_hi_.push_back(r.high);
    }
    names_ = p.observation_names();
    if (ss_ > 16 || as_ > 16) throw std::runtime_error("the state model takes at most 16 state variables and 16 actions");
    const int inputs = static_cast<int>(ss_ + as_);
    if (net_.inputs() != inputs || net_.outputs() != static_cast<int>(ss_) || net_.output != OutputKind::kLinear) {
      throw std::runtime_error("network 'd_state' must map " + std::to_string(inputs) + " inputs to " + std::to_string(ss_) +
                               " linear outputs");
    }
    tile_ = TileNetwork(FusedNetwork(net_));
  }

  const std::string& plant() const override { return plant_; }
  std::size_t state_size() const override { return ss_; }
  std::size_t action_size() const override { return as_; }
  std::vector<std::string> predicted() const override {
    std::vector<std::string> q = names_;
    q.emplace_back("reward");
    return q;
  }

  std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const override {
    return std::make_unique<StateWorkspace>(capacity, ss_, ss_ + as_, tile_.scratch_floats());
  }

  void step(ModelWorkspace& base, int n, const double* states, const double* actions, double* next,
            double* rewards) const override {
    auto& ws = static_cast<StateWorkspace&>(base);
    const auto cap = static_cast<std::size_t>(ws.capacity());
    constexpr std::size_t kMaxVars = 16;  // on the stack: step() never allocates
    double* vars[kMaxVars];
    const double* acts[kMaxVars];
    for (std::size_t v = 0; v < ss_; ++v) vars[v] = ws.columns.data() + v * cap;
    for (std::size_t j = 0; j < as_; ++j) acts[j] = ws.columns.data() + (ss_ + j) * cap;
    for (int i = 0; i < n; ++i) {
      const auto row = static_cast<std::size_t>(i);
      for (std::size_t v = 0; v < ss_; ++v) vars[v][i] = states[row * ss_ + v];
      for (std::size_t j = 0; j < as_; ++j) ws.columns[(ss_ + j) * cap + row] = actions[row * as_ + j];
    }
    step_columns(ws, n, vars, acts, rewards, ws.absorbed.data());
    for (int i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < ss_; ++v) next[static_cast<std::size_t>(i) * ss_ + v] = vars[v][i];
    }
  }

  bool has_column_step() const override { return true; }

  // Tile by tile: the inputs as floats (actions clamped to their ranges, as the plant
  // clamps them; NaN passes through), the network, then the update and the reward in
  // double. A partial last tile is padded with zeros.
  void step_columns(ModelWorkspace& base, int n, double* const* vars, const double* const* actions, double* rewards,
                    unsigned char* absorbed) const override {
    auto& ws = static_cast<StateWorkspace&>(base);
    constexpr int kTile = StateWorkspace::kTile;
    for (int i0 = 0; i0 < n; i0 += kTile) {
      const int m = std::min(kTile, n - i0);
      float* in = ws.in.data();
      for (std::size_t v = 0; v < ss_; ++v) {
        for (int j = 0; j < kTile; ++j) in[v * kTile + static_cast<std::size_t>(j)] = j < m ? static_cast<float>(vars[v][i0 + j]) : 0.0F;
      }
      for (std::size_t a = 0; a < as_; ++a) {
        for (int j = 0; j < kTile; ++j) {
          const double f = j < m ? actions[a][i0 + j] : 0.0;
          const double c = f > act_hi_[a] ? act_hi_[a] : (f < act_lo_[a] ? act_lo_[a] : f);
          in[(ss_ + a) * kTile + static_cast<std::size_t>(j)] = static_cast<float>(c);
        }
      }
      tile_.forward_tile(in, ws.scratch.data(), ws.deltas.data());
      for (int j = 0; j < m; ++j) {
        for (std::size_t v = 0; v < ss_; ++v) {
          const double x = vars[v][i0 + j] + static_cast<double>(ws.deltas[v * kTile + static_cast<std::size_t>(j)]);
          const double c = x > hi_[v] ? hi_[v] : (x < lo_[v] ? lo_[v] : x);
          vars[v][i0 + j] = c;
          ws.row[v] = c;
        }
        rewards[i0 + j] = in_goal_(ws.row) ? 0.0 : -1.0;
        absorbed[i0 + j] = 0;
      }
    }
  }

  bool in_goal(const double* state) const override { return in_goal_(std::span<const double>(state, ss_)); }
  double flops_per_step() const override { return tile_.flops_per_sample(); }
  nlohmann::json networks_json() const override { return {{"d_state", network_to_json(net_)}}; }

 private:
  std::string plant_;
  Network net_;
  TileNetwork tile_;
  bool (*in_goal_)(std::span<const double>) = nullptr;
  std::size_t ss_ = 0, as_ = 0;
  std::vector<double> lo_, hi_, act_lo_, act_hi_;
  std::vector<std::string> names_;
};

// Per state variable: the range over the rows' states and next states, widened by
// `margin` of its width on both sides.
CartpoleModel::Support cart_support(const plants::Dataset& d, const std::vector<std::size_t>& rows, double margin) {
  CartpoleModel::Support sp;
  if (margin < 0 || rows.empty()) return sp;
  sp.clip = true;
  sp.absorb = true;
  for (std::size_t k = 0; k < 4; ++k) {
    const int c = col(d, kCartState[k]);
    const int cn = col(d, std::string("next_") + kCartState[k]);
    double lo = d.at(rows[0], c), hi = lo;
    for (std::size_t r : rows) {
      lo = std::min({lo, d.at(r, c), d.at(r, cn)});
      hi = std::max({hi, d.at(r, c), d.at(r, cn)});
    }
    const double w = std::max(hi - lo, 1e-6);
    sp.lo[k] = lo - margin * w;
    sp.hi[k] = hi + margin * w;
  }
  return sp;
}

// IB: the model (IbWorldModel), its inputs and training live in ib_model.cpp.

// ---------------------------------------------------------------------------
// Training data
// ---------------------------------------------------------------------------
struct Split {
  std::vector<std::size_t> train_rows;
  std::vector<std::size_t> val_rows;
  std::vector<std::size_t> row_traj_begin;  // per data row: first row of its trajectory
  std::vector<int> val_trajs;
};

Split split_rows(const plants::Dataset& data, double fraction, std::uint64_t seed) {
  const std::vector<TrajectoryRange> trajs = trajectories(data);
  Split s;
  s.val_trajs = held_out_trajectories(trajs.size(), fraction, seed);
  s.row_traj_begin.resize(data.rows);
  for (std::size_t t = 0; t < trajs.size(); ++t) {
    const bool val = std::binary_search(s.val_trajs.begin(), s.val_trajs.end(), static_cast<int>(t));
    for (std::size_t r = trajs[t].begin; r < trajs[t].end; ++r) {
      s.row_traj_begin[r] = trajs[t].begin;
      (val ? s.val_rows : s.train_rows).push_back(r);
    }
  }
  return s;
}

// Inputs of the model networks for the given rows (one column per row).
MatrixF cart_inputs(const plants::Dataset& d, const std::vector<std::size_t>& rows) {
  const int th = col(d, "theta"), td = col(d, "theta_dot"), rh = col(d, "rho"), rd = col(d, "rho_dot"), fo = col(d, "force");
  MatrixF x(kCartInputs, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    const std::size_t r = rows[i];
    x(0, c) = static_cast<float>(std::sin(d.at(r, th)));
    x(1, c) = static_cast<float>(std::cos(d.at(r, th)));
    x(2, c) = static_cast<float>(d.at(r, td));
    x(3, c) = static_cast<float>(d.at(r, rh));
    x(4, c) = static_cast<float>(d.at(r, rd));
    x(5, c) = static_cast<float>(std::clamp(d.at(r, fo), -kMaxForce, kMaxForce));
  }
  return x;
}

// Target of cart-pole network k (0..3 the change of a state variable, 4 the goal).
MatrixF cart_targets(const plants::Dataset& d, const std::vector<std::size_t>& rows, int k) {
  MatrixF y(1, static_cast<Eigen::Index>(rows.size()));
  const int reward = col(d, "reward");
  const int cur = k < 4 ? col(d, kCartState[static_cast<std::size_t>(k)]) : -1;
  const int nxt = k < 4 ? col(d, std::string("next_") + kCartState[static_cast<std::size_t>(k)]) : -1;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t r = rows[i];
    double v = 0;
    if (k == 0) {
      v = wrap(d.at(r, nxt) - d.at(r, cur));
    } else if (k < 4) {
      v = d.at(r, nxt) - d.at(r, cur);
    } else {
      v = std::clamp(d.at(r, reward) + 1.0, 0.0, 1.0);
    }
    y(0, static_cast<Eigen::Index>(i)) = static_cast<float>(v);
  }
  return y;
}

// The state model's network inputs (state, then the actions clamped to their ranges)
// and targets (the change of each state variable), one column per row.
MatrixF state_inputs(const plants::Dataset& d, const std::vector<std::size_t>& rows) {
  const plants::Plant& plant = plants::shared_plant(d.plant);
  std::vector<int> cols;
  for (const std::string& s : plant.observation_names()) cols.push_back(col(d, s));
  for (const std::string& a : plant.action_names()) cols.push_back(col(d, a));
  const std::size_t ss = plant.observation_names().size();
  MatrixF x(static_cast<Eigen::Index>(cols.size()), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      double v = d.at(rows[i], cols[k]);
      if (k >= ss) v = std::clamp(v, plant.action_ranges()[k - ss].low, plant.action_ranges()[k - ss].high);
      x(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = static_cast<float>(v);
    }
  }
  return x;
}

MatrixF state_targets(const plants::Dataset& d, const std::vector<std::size_t>& rows) {
  const plants::Plant& plant = plants::shared_plant(d.plant);
  const std::vector<std::string>& names = plant.observation_names();
  MatrixF y(static_cast<Eigen::Index>(names.size()), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < names.size(); ++k) {
    const int cur = col(d, names[k]), nxt = col(d, "next_" + names[k]);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      y(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = static_cast<float>(d.at(rows[i], nxt) - d.at(rows[i], cur));
    }
  }
  return y;
}

// One network to fit: its data and the place its result goes.
struct Job {
  std::string name;
  MatrixF x_train, y_train, x_val, y_val;
  OutputKind kind;
  TrainConfig config;
  Network result;
  TrainReport report;
};

// Trains the jobs on up to `threads` threads. Each job's result depends only on
// its own data and seed, not on the scheduling.
void run_jobs(std::vector<Job>& jobs, int threads, const std::function<void(const std::string&)>& progress) {
  std::mutex mu;
  std::size_t next = 0;
  std::exception_ptr error;
  auto say = [&](const std::string& line) {
    if (!progress) return;
    std::lock_guard<std::mutex> lock(mu);
    progress(line);
  };
  auto worker = [&] {
    for (;;) {
      Job* job = nullptr;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (next >= jobs.size() || error) return;
        job = &jobs[next++];
      }
      try {
        job->result = train_network(job->x_train, job->y_train, job->x_val, job->y_val, job->kind, job->config, &job->report,
                                    [&](int epoch, double val) {
                                      if (epoch % 25 == 0) say(job->name + ": epoch " + std::to_string(epoch) + " held-out rmse " + std::to_string(val));
                                    });
        say(job->name + ": done after " + std::to_string(job->report.epochs) + " epochs (best " +
            std::to_string(job->report.best_epoch) + "), held-out rmse " + std::to_string(job->report.validation_rmse));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

nlohmann::json report_json(const Job& job) {
  return {{"epochs", job.report.epochs}, {"best_epoch", job.report.best_epoch},
          {"train_rmse", job.report.train_rmse}, {"validation_rmse", job.report.validation_rmse},
          {"train_rows", job.x_train.cols()}, {"validation_rows", job.x_val.cols()}};
}

// ---------------------------------------------------------------------------
// Model kinds: each plant's world model (its training defaults, its training and its
// file reader), found by plant name. The plant registry (plants/registry.hpp) may
// include nothing of the trainer's, so the models are registered here.
// ---------------------------------------------------------------------------

// What a kind's training works with: the data, its split and the configuration, and
// the networks to fit (trained together by run_jobs, their records kept in the file).
struct Training {
  const plants::Dataset& data;
  const Split& split;
  const ModelTrainConfig& config;
  const std::function<void(const std::string&)>& progress;
  std::vector<Job> jobs;
  nlohmann::json networks = nlohmann::json::object();  // records of networks trained outside jobs (IB)

  void add_job(std::string name, MatrixF xt, MatrixF yt, MatrixF xv, MatrixF yv, OutputKind kind) {
    Job job{std::move(name), std::move(xt), std::move(yt), std::move(xv), std::move(yv), kind, config.net, {}, {}};
    job.config.seed = child_seed(config.seed, SeedStream::kCartpoleNetwork, jobs.size());
    jobs.push_back(std::move(job));
  }
  void run() {
    const int threads = config.threads > 0 ? config.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    run_jobs(jobs, threads, progress);
  }
};

// A model file's networks by name; a missing one is an error naming it.
using NetworkReader = std::function<Network(const char* name)>;

struct ModelKind {
  ModelTrainConfig (*defaults)();
  std::unique_ptr<WorldModel> (*train)(Training& training);
  std::unique_ptr<WorldModel> (*read)(const nlohmann::json& file, const std::string& plant, const NetworkReader& net,
                                      const std::string& where);
};

// A low-dimensional smooth map (the cart-pole, the state model) needs no more than
// 32-wide layers; the rollout cost is dominated by the hidden 32x32 product (64 would
// cost 3x).
ModelTrainConfig small_smooth_defaults() {
  ModelTrainConfig c;
  c.net.hidden = {32, 32};
  c.net.max_epochs = 400;
  c.net.batch_size = 64;
  c.net.patience = 40;
  c.net.learning_rate = 2e-3F;
  return c;
}

ModelTrainConfig ib_defaults() {
  ModelTrainConfig c;
  c.net.hidden = {64, 64};
  c.net.max_epochs = 80;
  c.net.batch_size = 128;
  c.net.patience = 12;
  c.net.learning_rate = 1e-3F;
  return c;
}

std::unique_ptr<WorldModel> train_cartpole(Training& t) {
  const plants::Dataset& data = t.data;
  const Split& split = t.split;
  const MatrixF xt = cart_inputs(data, split.train_rows);
  const MatrixF xv = cart_inputs(data, split.val_rows);
  if (t.config.cartpole_joint) {
    // One network, the four changes as its rows (each normalised on its own).
    auto joint_targets = [&](const std::vector<std::size_t>& rows) {
      MatrixF y(4, static_cast<Eigen::Index>(rows.size()));
      for (int k = 0; k < 4; ++k) y.row(k) = cart_targets(data, rows, k);
      return y;
    };
    t.add_job("d_state", xt, joint_targets(split.train_rows), xv, joint_targets(split.val_rows), OutputKind::kLinear);
  } else {
    for (int k = 0; k < 4; ++k) {
      t.add_job(std::string("d_") + kCartState[static_cast<std::size_t>(k)], xt, cart_targets(data, split.train_rows, k), xv,
                cart_targets(data, split.val_rows, k), OutputKind::kLinear);
    }
  }
  t.add_job("goal", xt, cart_targets(data, split.train_rows, 4), xv, cart_targets(data, split.val_rows, 4), OutputKind::kLogistic);
  t.run();
  std::vector<Network> deltas;
  for (std::size_t k = 0; k + 1 < t.jobs.size(); ++k) deltas.push_back(t.jobs[k].result);
  return std::make_unique<CartpoleModel>(std::move(deltas), t.jobs.back().result, t.config.cartpole_reward,
                                         cart_support(data, split.train_rows, t.config.support_margin));
}

std::unique_ptr<WorldModel> train_ib(Training& t) {
  IbTrained ib = train_ib_model(t.data, t.split.train_rows, t.split.val_rows, t.split.row_traj_begin, t.config, t.progress);
  t.networks = std::move(ib.networks);
  return std::move(ib.model);
}

std::unique_ptr<WorldModel> train_state(Training& t) {
  t.add_job("d_state", state_inputs(t.data, t.split.train_rows), state_targets(t.data, t.split.train_rows),
            state_inputs(t.data, t.split.val_rows), state_targets(t.data, t.split.val_rows), OutputKind::kLinear);
  t.run();
  return std::make_unique<StateModel>(t.data.plant, t.jobs.front().result);
}

std::unique_ptr<WorldModel> read_cartpole(const nlohmann::json& j, const std::string& /*plant*/, const NetworkReader& net,
                                          const std::string& where) {
  // The equations themselves (cartpole_equations.hpp): no networks.
  if (j.contains("options") && j["options"].is_object() && j["options"].contains("dynamics")) {
    const nlohmann::json& o = j["options"];
    if (o["dynamics"] != "equations") throw std::runtime_error(where + ": options.dynamics: expected \"equations\"");
    int substeps = 10;
    if (o.contains("substeps")) {
      if (!o["substeps"].is_number_integer() || o["substeps"] < 1 || o["substeps"] > 1000) {
        throw std::runtime_error(where + ": options.substeps: expected an integer in 1..1000");
      }
      substeps = o["substeps"].get<int>();
    }
    return make_cartpole_equations_model(substeps);
  }
  const nlohmann::json& nets = j["networks"];
  CartpoleReward reward = CartpoleReward::kExact;
  CartpoleModel::Support support;
  if (j.contains("options")) {
    const nlohmann::json& o = j["options"];
    if (!o.is_object()) throw std::runtime_error(where + ": options: not an object");
    if (o.contains("reward")) {
      if (!o["reward"].is_string()) throw std::runtime_error(where + ": options.reward: not a string");
      try {
        reward = cartpole_reward_from_name(o["reward"].get<std::string>());
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(where + ": options.reward: " + e.what());
      }
    }
    if (o.contains("support")) {
      const nlohmann::json& sp = o["support"];
      for (const char* key : {"lo", "hi"}) {
        if (!sp.is_object() || !sp.contains(key) || !sp[key].is_array() || sp[key].size() != 4) {
          throw std::runtime_error(where + ": options.support." + key + ": expected an array of 4 numbers");
        }
        for (std::size_t k = 0; k < 4; ++k) {
          if (!sp[key][k].is_number()) {
            throw std::runtime_error(where + ": options.support." + key + ": expected an array of 4 numbers");
          }
          (key[0] == 'l' ? support.lo : support.hi)[k] = sp[key][k].get<double>();
        }
      }
      for (std::size_t k = 0; k < 4; ++k) {
        if (!(support.lo[k] <= support.hi[k])) throw std::runtime_error(where + ": options.support: lo > hi");
      }
      support.clip = true;
      // Files without "mode" predate it and clipped.
      if (sp.contains("mode")) {
        if (!sp["mode"].is_string() || (sp["mode"] != "absorb" && sp["mode"] != "clip")) {
          throw std::runtime_error(where + ": options.support.mode: expected \"absorb\" or \"clip\"");
        }
        support.absorb = sp["mode"] == "absorb";
      }
    }
  }
  // d_state (one joint network) or the paper's four networks.
  std::vector<Network> deltas;
  if (nets.contains("d_state")) {
    deltas.push_back(net("d_state"));
  } else {
    for (const char* name : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) deltas.push_back(net(name));
  }
  return std::make_unique<CartpoleModel>(std::move(deltas), net("goal"), reward, support);
}

std::unique_ptr<WorldModel> read_ib(const nlohmann::json& j, const std::string& /*plant*/, const NetworkReader& /*net*/,
                                    const std::string& where) {
  return parse_ib_model(j, where);
}

std::unique_ptr<WorldModel> read_state(const nlohmann::json& /*j*/, const std::string& plant, const NetworkReader& net,
                                       const std::string& /*where*/) {
  return std::make_unique<StateModel>(plant, net("d_state"));
}

const ModelKind* find_model_kind(const std::string& plant) {
  static const ModelKind kCartpole{small_smooth_defaults, train_cartpole, read_cartpole};
  static const ModelKind kIb{ib_defaults, train_ib, read_ib};
  // Every other goal plant whose observation is its whole state and whose reward is
  // the goal rule (the mountain car): one network for the change of the state.
  static const ModelKind kState{small_smooth_defaults, train_state, read_state};
  if (plant == "cartpole") return &kCartpole;
  if (plant == "ib") return &kIb;
  const plants::PlantInfo* info = plants::find_plant_info(plant);
  if (info != nullptr && info->observation_is_state && info->has_goal && info->in_goal != nullptr) return &kState;
  return nullptr;
}

const ModelKind& model_kind(const std::string& plant) {
  const ModelKind* kind = find_model_kind(plant);
  if (kind == nullptr) throw std::runtime_error("no world model for plant '" + plant + "' (known: " + plants::known_plant_names() + ")");
  return *kind;
}

}  // namespace

// ---------------------------------------------------------------------------
// Data sets
// ---------------------------------------------------------------------------
void check_dataset(const plants::Dataset& data, const std::string& plant, const std::string& where, std::size_t min_rows) {
  if (data.plant != plant) {
    throw std::runtime_error(where + ": data set is for plant '" + data.plant + "', expected '" + plant + "'");
  }
  const std::vector<std::string> cols = required_columns(plant);
  for (const std::string& name : cols) {
    if (data.column(name) < 0) throw std::runtime_error(where + ": missing column '" + name + "'");
  }
  if (data.rows < min_rows) {
    throw std::runtime_error(where + ": too few rows: " + std::to_string(data.rows) + " (need at least " + std::to_string(min_rows) + ")");
  }
  for (const std::string& name : cols) {
    const int c = data.column(name);
    for (std::size_t r = 0; r < data.rows; ++r) {
      if (!std::isfinite(data.at(r, c))) {
        // Line numbers count the header as line 1.
        throw std::runtime_error(where + ":" + std::to_string(r + 2) + ": column '" + name + "' is not a finite number");
      }
    }
  }
  const int traj = data.column("traj");
  const int step = data.column("step");
  for (std::size_t r = 1; r < data.rows; ++r) {
    if (data.at(r, traj) == data.at(r - 1, traj) && data.at(r, step) != data.at(r - 1, step) + 1) {
      throw std::runtime_error(where + ":" + std::to_string(r + 2) + ": step " + std::to_string(data.at(r, step)) +
                               " does not follow step " + std::to_string(data.at(r - 1, step)) + " of the same trajectory");
    }
  }
  if (trajectories(data).size() < 2) throw std::runtime_error(where + ": too few trajectories: need at least 2 (one is held out)");
}

std::vector<TrajectoryRange> trajectories(const plants::Dataset& data) {
  std::vector<TrajectoryRange> out;
  const int traj = data.column("traj");
  if (traj < 0) throw std::runtime_error("data set has no column 'traj'");
  std::size_t begin = 0;
  for (std::size_t r = 1; r <= data.rows; ++r) {
    if (r == data.rows || data.at(r, traj) != data.at(r - 1, traj)) {
      if (r > begin) out.push_back({begin, r});
      begin = r;
    }
  }
  return out;
}

void ib_window(const plants::Dataset& data, std::size_t row, std::size_t traj_begin, double* out) {
  std::array<int, kIbObs> cols{};
  for (std::size_t j = 0; j < kIbObs; ++j) cols[j] = col(data, kIbObsNames[j]);
  for (std::size_t k = 0; k < kIbHistory; ++k) {
    const std::size_t r = row >= traj_begin + k ? row - k : traj_begin;
    for (std::size_t j = 0; j < kIbObs; ++j) out[kIbObs * k + j] = data.at(r, cols[j]);
  }
}

void model_state_of_row(const std::string& plant, const plants::Dataset& d, std::size_t row, std::size_t traj_begin,
                        double* out) {
  if (plant == "ib") {
    ib_window(d, row, traj_begin, out);
    return;
  }
  const plants::Plant& p = plants::shared_plant(plant);
  for (std::size_t k = 0; k < p.observation_names().size(); ++k) out[k] = d.at(row, col(d, p.observation_names()[k]));
}

std::uint64_t dataset_fingerprint(const plants::Dataset& data) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  mix(data.plant.data(), data.plant.size());
  mix(&data.rows, sizeof data.rows);
  mix(data.values.data(), data.values.size() * sizeof(double));
  return h;
}

// ---------------------------------------------------------------------------
// Training
// ---------------------------------------------------------------------------
bool has_world_model(const std::string& plant) { return find_model_kind(plant) != nullptr; }

ModelTrainConfig default_train_config(const std::string& plant) { return model_kind(plant).defaults(); }

std::unique_ptr<WorldModel> train_world_model(const plants::Dataset& data, const std::string& where,
                                              const ModelTrainConfig& config,
                                              const std::function<void(const std::string&)>& progress) {
  const ModelKind& kind = model_kind(data.plant);
  check_dataset(data, data.plant, where);
  const Split split = split_rows(data, config.validation_fraction, config.seed);
  Training training{data, split, config, progress, {}, nlohmann::json::object()};
  std::unique_ptr<WorldModel> model = kind.train(training);
  nlohmann::json nets = std::move(training.networks);
  for (const Job& job : training.jobs) nets[job.name] = report_json(job);
  model->training = {{"data", where},
                     {"data_rows", data.rows},
                     {"data_fingerprint", std::to_string(dataset_fingerprint(data))},
                     {"seed", config.seed},
                     {"validation_trajectories", split.val_trajs},
                     {"hidden", config.net.hidden},
                     {"networks", nets}};
  return model;
}

// ---------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------
std::string world_model_to_json(const WorldModel& model) {
  nlohmann::json j{{"format", kModelFormat},
                   {"format_version", kModelFormatVersion},
                   {"plant", model.plant()},
                   {"networks", model.networks_json()},
                   {"training", model.training}};
  const nlohmann::json options = model.options_json();
  if (!options.is_null()) j["options"] = options;
  return j.dump(1);
}

void save_world_model(const WorldModel& model, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << world_model_to_json(model) << '\n';
  if (!out.flush()) throw std::runtime_error(path + ": write failed");
}

std::unique_ptr<WorldModel> parse_world_model(const std::string& text, const std::string& where,
                                              const std::string& expected_plant) {
  nlohmann::json j;
  try {
    j = policy::parse_bounded_json(text);
  } catch (const policy::JsonTooDeep& e) {
    throw std::runtime_error(where + ": " + e.what());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(where + ": not a complete JSON document (truncated?): " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    // A number such as 1e999 that overflows a double (found by tests/fuzz, fuzz_world_model).
    throw std::runtime_error(where + ": a number is out of the double range: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(where + ": not a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != kModelFormat) {
    throw std::runtime_error(where + ": format: expected \"" + std::string(kModelFormat) + "\"");
  }
  if (!j.contains("format_version") || !j["format_version"].is_number_integer()) {
    throw std::runtime_error(where + ": format_version: missing or not an integer");
  }
  // Compared as JSON numbers: get<int>() read 4294967297 as 1.
  if (j["format_version"] != kModelFormatVersion) {
    throw std::runtime_error(where + ": format_version " + j["format_version"].dump() +
                             " is not supported (this build reads version " + std::to_string(kModelFormatVersion) + ")");
  }
  if (!j.contains("plant") || !j["plant"].is_string()) throw std::runtime_error(where + ": plant: missing");
  const std::string plant = j["plant"].get<std::string>();
  if (!expected_plant.empty() && plant != expected_plant) {
    throw std::runtime_error(where + ": model is for plant '" + plant + "', expected '" + expected_plant + "'");
  }
  if (!j.contains("networks") || !j["networks"].is_object()) throw std::runtime_error(where + ": networks: missing");
  const nlohmann::json& nets = j["networks"];
  auto net = [&](const char* name) {
    if (!nets.contains(name)) throw std::runtime_error(where + ": networks." + name + ": missing");
    return network_from_json(nets[name], where + ": networks." + name);
  };
  std::unique_ptr<WorldModel> model;
  try {
    const ModelKind* kind = find_model_kind(plant);
    if (kind == nullptr) throw std::runtime_error("plant: unknown plant '" + plant + "' (known: " + plants::known_plant_names() + ")");
    model = kind->read(j, plant, net, where);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;
    throw std::runtime_error(where + ": " + msg);
  }
  if (j.contains("training")) model->training = j["training"];
  return model;
}

const char* cartpole_reward_name(CartpoleReward r) {
  switch (r) {
    case CartpoleReward::kExact: return "exact";
    case CartpoleReward::kGoalGated: return "goal_gated";
    case CartpoleReward::kGoalNetwork: return "goal_network";
  }
  return "exact";
}

CartpoleReward cartpole_reward_from_name(const std::string& name) {
  if (name == "exact") return CartpoleReward::kExact;
  if (name == "goal_gated") return CartpoleReward::kGoalGated;
  if (name == "goal_network") return CartpoleReward::kGoalNetwork;
  throw std::runtime_error("unknown cart-pole reward '" + name + "' (known: exact, goal_gated, goal_network)");
}

std::unique_ptr<WorldModel> with_cartpole_reward(const WorldModel& model, CartpoleReward reward) {
  const auto* cp = dynamic_cast<const CartpoleModel*>(&model);
  if (cp == nullptr) throw std::runtime_error("with_cartpole_reward: model is for plant '" + model.plant() + "'");
  return cp->with_reward(reward);
}

std::unique_ptr<WorldModel> load_world_model(const std::string& path, const std::string& expected_plant) {
  std::ifstream in = policy::open_input_file(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_world_model(ss.str(), path, expected_plant);
}

// ---------------------------------------------------------------------------
// Evaluation
// ---------------------------------------------------------------------------
namespace {

void action_of_row(const std::string& plant, const plants::Dataset& d, std::size_t row, double* out) {
  const plants::Plant& p = plants::shared_plant(plant);
  for (std::size_t k = 0; k < p.action_names().size(); ++k) out[k] = d.at(row, col(d, p.action_names()[k]));
}

// Predicted quantity q from the model's next state and reward, and its recorded value.
struct Quantity {
  std::string name;
  int state_index;  // -1: from the reward
  bool angle;
  std::string column;  // recorded next value ("" with state_index -1: the reward)
  double reward_offset;
};

std::vector<Quantity> quantities(const std::string& plant) {
  if (plant == "cartpole") {
    return {{"theta", 0, true, "next_theta", 0}, {"theta_dot", 1, false, "next_theta_dot", 0},
            {"rho", 2, false, "next_rho", 0}, {"rho_dot", 3, false, "next_rho_dot", 0},
            {"goal", -1, false, "reward", 1.0}};
  }
  if (plant == "ib") return {{"c", 4, false, "next_c", 0}, {"f", 5, false, "next_f", 0}, {"reward", -1, false, "reward", 0}};
  std::vector<Quantity> qs;
  const std::vector<std::string>& names = plants::shared_plant(plant).observation_names();
  for (std::size_t k = 0; k < names.size(); ++k) qs.push_back({names[k], static_cast<int>(k), false, "next_" + names[k], 0});
  qs.push_back({"reward", -1, false, "reward", 0});
  return qs;
}

double error_of(const Quantity& q, const plants::Dataset& d, std::size_t row, const double* next, double reward) {
  const double recorded = d.at(row, col(d, q.column)) + q.reward_offset;
  const double predicted = q.state_index >= 0 ? next[q.state_index] : reward + q.reward_offset;
  return q.angle ? wrap(predicted - recorded) : predicted - recorded;
}

}  // namespace

nlohmann::json evaluate_world_model(const WorldModel& model, const plants::Dataset& data, int horizon) {
  const std::string& plant = model.plant();
  check_dataset(data, plant, "data set", 2);
  const int k_steps = horizon > 0 ? horizon : (plant == "ib" ? 100 : 50);
  const std::vector<TrajectoryRange> trajs = trajectories(data);

  // Held-out trajectories: those recorded at training when this is the training set.
  std::vector<int> eval_trajs;
  bool held_out = false;
  const nlohmann::json& tr = model.training;
  if (tr.contains("data_fingerprint") && tr["data_fingerprint"] == std::to_string(dataset_fingerprint(data)) &&
      tr.contains("validation_trajectories")) {
    eval_trajs = tr["validation_trajectories"].get<std::vector<int>>();
    held_out = true;
  } else {
    for (std::size_t t = 0; t < trajs.size(); ++t) eval_trajs.push_back(static_cast<int>(t));
  }

  const std::vector<Quantity> qs = quantities(plant);
  const std::size_t ss = model.state_size();
  const std::size_t as = model.action_size();
  constexpr int kChunk = 1024;
  auto ws = model.make_workspace(kChunk);

  // One-step errors over every row of the evaluated trajectories.
  std::vector<double> one_sq(qs.size(), 0.0);
  std::size_t one_n = 0;
  {
    std::vector<std::size_t> rows, begins;
    for (int t : eval_trajs) {
      for (std::size_t r = trajs[static_cast<std::size_t>(t)].begin; r < trajs[static_cast<std::size_t>(t)].end; ++r) {
        rows.push_back(r);
        begins.push_back(trajs[static_cast<std::size_t>(t)].begin);
      }
    }
    std::vector<double> s(kChunk * ss), a(kChunk * as), nx(kChunk * ss), rw(kChunk);
    for (std::size_t start = 0; start < rows.size(); start += kChunk) {
      const int n = static_cast<int>(std::min<std::size_t>(kChunk, rows.size() - start));
      for (int i = 0; i < n; ++i) {
        model_state_of_row(plant, data, rows[start + static_cast<std::size_t>(i)], begins[start + static_cast<std::size_t>(i)], &s[static_cast<std::size_t>(i) * ss]);
        action_of_row(plant, data, rows[start + static_cast<std::size_t>(i)], &a[static_cast<std::size_t>(i) * as]);
      }
      model.step(*ws, n, s.data(), a.data(), nx.data(), rw.data());
      for (int i = 0; i < n; ++i) {
        for (std::size_t q = 0; q < qs.size(); ++q) {
          const double e = error_of(qs[q], data, rows[start + static_cast<std::size_t>(i)], &nx[static_cast<std::size_t>(i) * ss], rw[static_cast<std::size_t>(i)]);
          one_sq[q] += e * e;
        }
      }
      one_n += static_cast<std::size_t>(n);
    }
  }

  // Open loop: from starts every K/2 rows (IB: after a full window), K steps under
  // the recorded actions, against the recorded trajectory.
  std::vector<std::size_t> starts, start_begin;
  const std::size_t warm = plant == "ib" ? kIbHistory - 1 : 0;
  const auto stride = static_cast<std::size_t>(std::max(1, k_steps / 2));
  for (int t : eval_trajs) {
    const TrajectoryRange& tr_r = trajs[static_cast<std::size_t>(t)];
    for (std::size_t r = tr_r.begin + warm; r + static_cast<std::size_t>(k_steps) <= tr_r.end; r += stride) {
      starts.push_back(r);
      start_begin.push_back(tr_r.begin);
    }
  }
  std::vector<double> ol_sq(qs.size(), 0.0), last_sq(qs.size(), 0.0);
  std::size_t ol_n = 0, last_n = 0;
  for (std::size_t c0 = 0; c0 < starts.size(); c0 += kChunk) {
    const int n = static_cast<int>(std::min<std::size_t>(kChunk, starts.size() - c0));
    std::vector<double> s(static_cast<std::size_t>(n) * ss), nx(s.size()), a(static_cast<std::size_t>(n) * as), rw(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) model_state_of_row(plant, data, starts[c0 + static_cast<std::size_t>(i)], start_begin[c0 + static_cast<std::size_t>(i)], &s[static_cast<std::size_t>(i) * ss]);
    for (int k = 0; k < k_steps; ++k) {
      for (int i = 0; i < n; ++i) action_of_row(plant, data, starts[c0 + static_cast<std::size_t>(i)] + static_cast<std::size_t>(k), &a[static_cast<std::size_t>(i) * as]);
      model.step(*ws, n, s.data(), a.data(), nx.data(), rw.data());
      for (int i = 0; i < n; ++i) {
        const std::size_t row = starts[c0 + static_cast<std::size_t>(i)] + static_cast<std::size_t>(k);
        for (std::size_t q = 0; q < qs.size(); ++q) {
          const double e = error_of(qs[q], data, row, &nx[static_cast<std::size_t>(i) * ss], rw[static_cast<std::size_t>(i)]);
          ol_sq[q] += e * e;
          if (k == k_steps - 1) last_sq[q] += e * e;
        }
      }
      ol_n += static_cast<std::size_t>(n);
      if (k == k_steps - 1) last_n += static_cast<std::size_t>(n);
      std::swap(s, nx);
    }
  }

  nlohmann::json per = nlohmann::json::object();
  for (std::size_t q = 0; q < qs.size(); ++q) {
    per[qs[q].name] = {{"one_step_rmse", std::sqrt(one_sq[q] / static_cast<double>(std::max<std::size_t>(1, one_n)))},
                       {"open_loop_rmse", ol_n ? std::sqrt(ol_sq[q] / static_cast<double>(ol_n)) : 0.0},
                       {"open_loop_rmse_at_k", last_n ? std::sqrt(last_sq[q] / static_cast<double>(last_n)) : 0.0}};
  }
  return {{"plant", plant},
          {"held_out", held_out},
          {"rows", one_n},
          {"open_loop_k", k_steps},
          {"open_loop_starts", starts.size()},
          {"quantities", per}};
}

}  // namespace fuzzyrl::trainer
