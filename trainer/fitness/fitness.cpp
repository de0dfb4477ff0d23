// The fitness engines: model rollouts (cart-pole, IB) and real-plant rollouts.
#include "trainer/fitness/fitness.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <thread>

#include "plants/ib/ib_plant.hpp"
#include "plants/plant.hpp"
#include "plants/random.hpp"
#include "plants/registry.hpp"
#include "trainer/fitness/thread_pool.hpp"

namespace fuzzyrl::trainer {
namespace {

constexpr int kIbHistory = 30;
constexpr int kIbObs = 6;
constexpr int kIbWindow = kIbHistory * kIbObs;

using plants::splitmix64;

// Uniform [0, 1) from 53 bits, our own mapping so every platform draws the same.
double unit(std::mt19937_64& rng) { return plants::unit_from_bits(rng()); }

const policy::PlantSpec& spec_of(const std::string& plant) {
  const policy::PlantSpec* spec = policy::find_plant_spec(plant);
  if (spec == nullptr) throw std::invalid_argument("unknown plant '" + plant + "' (known: " + plants::known_plant_names() + ")");
  return *spec;
}

bool is_test(const FitnessSetup& setup) { return setup.states == StateSet::kTest; }

// Cart-pole goal shaping (FitnessSetup::goal_shaping): how far the pole's tip is from
// upright over the track's centre, in [0, 1).
double tip_cost(double theta, double rho) {
  const double dx = rho + std::sin(theta);
  const double dy = 1.0 - std::cos(theta);
  return 1.0 - std::exp(-0.5 * (dx * dx + dy * dy));
}

// Per-policy F from per-rollout returns (and the shaping costs, empty when off),
// summed in start-state order.
void reduce(std::span<const double> returns, std::span<const double> shaping, std::span<const unsigned char> success,
            std::size_t n_policies, std::size_t n_states, double failure_penalty, std::span<FitnessResult> out) {
  for (std::size_t p = 0; p < n_policies; ++p) {
    double sum = 0.0;
    std::size_t ok = 0;
    for (std::size_t s = 0; s < n_states; ++s) {
      sum += returns[p * n_states + s];
      if (!shaping.empty()) sum -= shaping[p * n_states + s];
      ok += success[p * n_states + s];
    }
    sum -= failure_penalty * static_cast<double>(n_states - ok);
    out[p].fitness = sum / static_cast<double>(n_states);
    out[p].success_rate = static_cast<double>(ok) / static_cast<double>(n_states);
    out[p].pruned = false;
  }
}

void check_batch(const policy::PlantSpec& spec, std::span<const policy::CompiledPolicy* const> policies,
                 std::span<FitnessResult> out) {
  if (out.size() != policies.size()) {
    throw std::invalid_argument("evaluate: " + std::to_string(policies.size()) + " policies but " +
                                std::to_string(out.size()) + " result slots");
  }
  for (std::size_t i = 0; i < policies.size(); ++i) {
    if (policies[i] == nullptr) throw std::invalid_argument("evaluate: policy " + std::to_string(i) + " is null");
    if (policies[i]->input_count() != spec.inputs.size() || policies[i]->action_count() != spec.actions.size()) {
      throw std::invalid_argument("evaluate: policy " + std::to_string(i) + " is not compiled for plant '" + spec.name + "'");
    }
  }
}

void check_floors(std::span<const policy::CompiledPolicy* const> policies, std::span<const double> floors) {
  if (!floors.empty() && floors.size() != policies.size()) {
    throw std::invalid_argument("evaluate: " + std::to_string(policies.size()) + " policies but " +
                                std::to_string(floors.size()) + " floors");
  }
  for (const double f : floors) {
    if (std::isnan(f)) throw std::invalid_argument("evaluate: a floor is NaN");
  }
}

// Policy p was stopped below its floor: its result says so, none of its rollouts counts
// as a success.
void mark_pruned(std::size_t p, std::size_t n_states, std::span<FitnessResult> out, std::vector<unsigned char>& success) {
  out[p] = FitnessResult{-std::numeric_limits<double>::infinity(), 0.0, true};
  std::fill_n(success.begin() + static_cast<std::ptrdiff_t>(p * n_states), n_states, 0);
}

// Start states in the model's layout (and for the real IB the full states).
struct Starts {
  std::vector<double> model;  // n x state_size
  std::vector<double> full;   // IB only: n x full_state_size
  std::size_t full_size = 0;
  int n = 0;
};

Starts make_starts(const FitnessSetup& setup, const ResolvedSetup& r, bool need_full, const plants::Plant* plant) {
  Starts st;
  st.n = r.n_states;
  const bool test = is_test(setup);
  if (plants::plant_info(setup.plant).evaluation_starts == plants::StartStates::kPlantReset) {
    st.model = reset_start_states(setup.plant, r.n_states, setup.seed, test);
    st.full = st.model;
    st.full_size = st.model.size() / static_cast<std::size_t>(r.n_states);
    return st;
  }
  if (setup.ib_starts == IbStarts::kLive) {
    const IbLiveStarts live = ib_live_starts(setup.ib_setpoint, r.n_states, setup.seed, test);
    st.model = live.windows;
    st.full = live.full;
    st.full_size = live.full_size;
    return st;
  }
  if (setup.data_path.empty() && !setup.data) {
    throw std::invalid_argument("IB start states come from a data set: give its path (--data)");
  }
  std::optional<plants::Dataset> read;
  if (!setup.data) read = plants::read_dataset(setup.data_path);
  const plants::Dataset& data = setup.data ? *setup.data : *read;
  check_dataset(data, "ib", setup.data_path);
  const std::vector<std::size_t> rows = ib_start_rows(data, r.n_states, setup.seed, test, setup.ib_starts);
  const std::vector<TrajectoryRange> trajs = trajectories(data);
  std::vector<std::size_t> begin_of(data.rows);
  for (const TrajectoryRange& t : trajs) std::fill(begin_of.begin() + static_cast<std::ptrdiff_t>(t.begin), begin_of.begin() + static_cast<std::ptrdiff_t>(t.end), t.begin);
  st.model.resize(rows.size() * kIbWindow);
  for (std::size_t i = 0; i < rows.size(); ++i) ib_window(data, rows[i], begin_of[rows[i]], &st.model[i * kIbWindow]);
  if (need_full) {
    const std::vector<std::string> names = plant->full_state_names();
    st.full_size = names.size();
    std::vector<int> cols;
    for (const std::string& name : names) {
      const int c = data.column("full_" + name);
      if (c < 0) throw std::runtime_error(setup.data_path + ": missing column 'full_" + name + "' (the real IB restarts from it)");
      cols.push_back(c);
    }
    st.full.resize(rows.size() * st.full_size);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t k = 0; k < cols.size(); ++k) st.full[i * st.full_size + k] = data.at(rows[i], cols[k]);
    }
  }
  return st;
}

// ---------------------------------------------------------------------------
// Model rollouts, in columns (every model has a column step: the cart-pole, the IB)
// ---------------------------------------------------------------------------
// Every (policy, start state) rollout of one evaluate() is a column of one flat range,
// policy-major (column c = policy c / n_states, state c % n_states). A task steps a
// contiguous run of up to kTaskColumns columns through the whole horizon: each time
// step the policies' actions for their columns (structure of arrays), then one model
// step over all of the task's columns in tiles. Columns are independent (the model's
// and the policy's column forms compute each column from its own values), so a
// rollout's return does not depend on the task it landed in, on the thread count or on
// the rest of the batch.
// A rollout absorbed at the data's edge stops costing: its rest (reward -1 at every
// step left) is added in closed form and its column removed. With floors, a task
// holds whole policies and a policy whose ceiling falls below its floor is removed
// with all its columns; the survivors are compacted so the tiles stay full.
class ColumnEngine final : public FitnessEngine {
 public:
  static constexpr std::size_t kTaskColumns = 1024;
  static constexpr std::size_t kTaskBytes = 32768;

  ColumnEngine(const FitnessSetup& setup, std::shared_ptr<const WorldModel> model)
      : spec_(spec_of(setup.plant)), model_(std::move(model)), r_(resolve(setup)), pool_(r_.threads) {
    starts_ = make_starts(setup, r_, false, nullptr);
    ss_ = model_->state_size();
    as_ = model_->action_size();
    cs_ = model_->column_state_size();
    shift_ = model_->column_shift();
    if (ss_ != spec_.inputs.size() || as_ != spec_.actions.size() || shift_ > cs_ || cs_ < ss_) {
      throw std::invalid_argument("model state/action sizes do not match plant '" + spec_.name + "'");
    }
    // A task's state columns stay within 32 KiB where they can (the cart-pole's 4
    // variables: 1,024 columns) and span at least 64 columns (the IB window's 180
    // variables: 64 columns, 90 KiB); with floors a task holds whole policies.
    for (std::size_t v = 0; v < ss_; ++v) col_of_.push_back(model_->column_of(v));
    task_columns_ = std::clamp<std::size_t>(kTaskBytes / (8 * cs_), 64, kTaskColumns);
    capacity_ = std::max(task_columns_, static_cast<std::size_t>(starts_.n));
    for (int w = 0; w < pool_.size(); ++w) workers_.push_back(make_worker());
  }

  const policy::PlantSpec& spec() const override { return spec_; }
  std::uint64_t evaluations() const override { return evaluations_.load(); }
  std::uint64_t pruned_evaluations() const override { return pruned_.load(); }
  std::uint64_t model_steps() const override { return steps_.load(); }
  std::span<const double> rollout_returns() const override { return returns_; }
  std::span<const unsigned char> rollout_success() const override { return success_; }

  using FitnessEngine::evaluate;
  void evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                std::span<const double> floors) override {
    check_batch(spec_, policies, out);
    check_floors(policies, floors);
    const std::size_t n_states = static_cast<std::size_t>(starts_.n);
    const std::size_t total = policies.size() * n_states;
    returns_.assign(total, 0.0);
    shaping_.assign(r_.goal_shaping > 0 ? total : 0, 0.0);
    success_.assign(total, 0);
    policy_pruned_.assign(policies.size(), 0);
    std::size_t scratch = 0;
    for (const policy::CompiledPolicy* p : policies) scratch = std::max(scratch, p->column_scratch_size());
    for (Worker& w : workers_) {
      if (w.scratch.size() < scratch) w.scratch.resize(scratch);
    }
    // Only goal plants prune (see FitnessEngine::evaluate).
    const bool prune = plants::plant_info(spec_.name).has_goal &&
                       std::any_of(floors.begin(), floors.end(), [](double f) { return std::isfinite(f); });
    // Tasks: whole policies with floors (a policy's ceiling needs all its columns),
    // else equal runs of columns, at least one per thread.
    std::size_t per_task = 0;
    if (prune) {
      per_task = std::max<std::size_t>(1, task_columns_ / n_states) * n_states;
    } else {
      const std::size_t threads = static_cast<std::size_t>(pool_.size());
      per_task = std::min(task_columns_, (total + threads - 1) / threads);
      per_task = std::max<std::size_t>(1, per_task);
    }
    const std::size_t tasks = (total + per_task - 1) / per_task;
    pool_.run(tasks, [&](std::size_t task, int worker) {
      const std::size_t c0 = task * per_task;
      rollout(policies, floors, prune, c0, std::min(total, c0 + per_task), workers_[static_cast<std::size_t>(worker)]);
    });
    reduce(returns_, shaping_, success_, policies.size(), n_states, r_.failure_penalty, out);
    for (std::size_t p = 0; p < policies.size(); ++p) {
      if (policy_pruned_[p] == 0) continue;
      mark_pruned(p, n_states, out, success_);
      ++pruned_;
    }
    evaluations_ += policies.size();
  }

 private:
  // A run of columns of one policy inside a task's arrays.
  struct Segment {
    std::size_t policy;
    std::size_t begin;
    std::size_t end;
  };
  struct Worker {
    std::unique_ptr<ModelWorkspace> ws;
    std::vector<double> store;     // cs_ x capacity: one block per column variable
    std::vector<double*> var;      // column variable k's block (rotated by window models)
    std::vector<double*> var_at;   // the same offset to a segment, for the policy
    std::vector<double> act_store;  // as_ x capacity
    std::vector<double*> act;       // action j's block, and offset to a segment
    std::vector<double*> act_at;
    std::vector<double> rewards, ret, shaping, scratch, row;
    std::vector<unsigned char> absorbed, done;
    std::vector<std::size_t> column;  // the flat column each slot holds
    std::vector<Segment> segments;
    std::vector<double> finished;  // per segment: what its removed columns sum to
  };

  Worker make_worker() const {
    Worker w;
    w.ws = model_->make_workspace(static_cast<int>(capacity_));
    w.store.resize(cs_ * capacity_);
    for (std::size_t k = 0; k < cs_; ++k) w.var.push_back(w.store.data() + k * capacity_);
    w.var_at.resize(ss_);
    w.act_store.resize(as_ * capacity_);
    for (std::size_t j = 0; j < as_; ++j) w.act.push_back(w.act_store.data() + j * capacity_);
    w.act_at.resize(as_);
    for (auto* v : {&w.rewards, &w.ret, &w.shaping}) v->resize(capacity_);
    w.row.resize(ss_);
    w.absorbed.resize(capacity_);
    w.done.resize(capacity_);
    w.column.resize(capacity_);
    w.segments.reserve(capacity_ + 1);
    w.finished.reserve(capacity_ + 1);
    return w;
  }

  bool in_goal(Worker& w, std::size_t i) const {
    for (std::size_t v = 0; v < ss_; ++v) w.row[v] = w.var[col_of_[v]][i];
    return model_->in_goal(w.row.data());
  }

  // A finished column's figures into the engine's per-rollout arrays; returns what it
  // adds to its policy's F sum.
  double finish(const Worker& w, std::size_t i, bool success_known, bool success) {
    const std::size_t c = w.column[i];
    returns_[c] = w.ret[i];
    if (!shaping_.empty()) shaping_[c] = w.shaping[i];
    const bool ok = success_known && success;
    success_[c] = ok ? 1 : 0;
    return w.ret[i] - w.shaping[i] - (ok ? 0.0 : r_.failure_penalty);
  }

  // Columns [c0, c1) of the flat range through the horizon. No allocation.
  void rollout(std::span<const policy::CompiledPolicy* const> policies, std::span<const double> floors, bool prune,
               std::size_t c0, std::size_t c1, Worker& w) {
    const std::size_t n_states = static_cast<std::size_t>(starts_.n);
    std::size_t n = c1 - c0;
    w.segments.clear();
    w.finished.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t c = c0 + i;
      const std::size_t s = c % n_states;
      for (std::size_t v = 0; v < ss_; ++v) w.var[col_of_[v]][i] = starts_.model[s * ss_ + v];
      w.column[i] = c;
      w.ret[i] = 0.0;
      w.shaping[i] = 0.0;
      if (w.segments.empty() || w.segments.back().policy != c / n_states) {
        if (!w.segments.empty()) w.segments.back().end = i;
        w.segments.push_back(Segment{c / n_states, i, n});
        w.finished.push_back(0.0);
      }
    }
    model_->init_columns(static_cast<int>(n), w.var.data());
    double discount = 1.0;
    std::uint64_t steps = 0;
    for (int t = 0; t < r_.horizon && n > 0; ++t) {
      steps += n;
      for (const Segment& seg : w.segments) {
        for (std::size_t v = 0; v < ss_; ++v) w.var_at[v] = w.var[col_of_[v]] + seg.begin;
        for (std::size_t j = 0; j < as_; ++j) w.act_at[j] = w.act[j] + seg.begin;
        policies[seg.policy]->evaluate_columns(w.var_at.data(), seg.end - seg.begin, w.act_at.data(), w.scratch);
      }
      model_->step_columns(*w.ws, static_cast<int>(n), w.var.data(), w.act.data(), w.rewards.data(), w.absorbed.data());
      // A window model wrote the new observation over the oldest lag: rotate it to lag 0.
      if (shift_ > 0) std::rotate(w.var.begin(), w.var.end() - static_cast<std::ptrdiff_t>(shift_), w.var.end());
      for (std::size_t i = 0; i < n; ++i) w.ret[i] += discount * w.rewards[i];
      if (r_.goal_shaping > 0) {
        // A rollout absorbed at the data's edge pays the full cost: where it stopped is
        // no achievement (a policy could otherwise leave the data fast near the top and
        // rest there).
        for (std::size_t i = 0; i < n; ++i) {
          if (w.rewards[i] >= 0) continue;
          const double cost = w.absorbed[i] != 0 ? 1.0 : tip_cost(w.var[col_of_[0]][i], w.var[col_of_[2]][i]);
          w.shaping[i] += discount * r_.goal_shaping * cost;
        }
      }
      discount *= r_.gamma;
      const int steps_left = r_.horizon - 1 - t;
      if (steps_left == 0) break;
      bool removed = false;
      // Absorbed rollouts: reward -1 (and the full shaping weight) at every step left.
      const double rest = r_.gamma == 1.0 ? discount * steps_left
                                          : discount * (1.0 - std::pow(r_.gamma, steps_left)) / (1.0 - r_.gamma);
      for (std::size_t g = 0; g < w.segments.size(); ++g) {
        const Segment& seg = w.segments[g];
        for (std::size_t i = seg.begin; i < seg.end; ++i) {
          w.done[i] = w.absorbed[i];
          if (w.absorbed[i] == 0) continue;
          w.ret[i] -= rest;
          w.shaping[i] += rest * r_.goal_shaping;
          w.finished[g] += finish(w, i, true, in_goal(w, i));
          removed = true;
        }
      }
      if (prune) {
        for (std::size_t g = 0; g < w.segments.size(); ++g) {
          const Segment& seg = w.segments[g];
          // The most the policy can still reach: its finished columns as they are, the
          // others earning 0 from here and ending in the goal.
          double ceiling = w.finished[g];
          for (std::size_t i = seg.begin; i < seg.end; ++i) {
            if (w.done[i] == 0) ceiling += w.ret[i] - w.shaping[i];
          }
          const double floor_sum = floors[seg.policy] * static_cast<double>(n_states);
          // Rounding between the closed-form rest and the step-by-step sums is ~1e-13
          // of a return; the margin keeps "certain" certain.
          const double margin = 1e-9 * (1.0 + std::abs(floor_sum));
          if (!(std::isfinite(floor_sum) && ceiling < floor_sum - margin)) continue;
          policy_pruned_[seg.policy] = 1;
          for (std::size_t i = seg.begin; i < seg.end; ++i) {
            if (w.done[i] == 0) (void)finish(w, i, false, false);
            w.done[i] = 1;
          }
          removed = true;
        }
      }
      if (removed) n = compact(w);
    }
    for (std::size_t i = 0; i < n; ++i) (void)finish(w, i, true, in_goal(w, i));
    steps_ += steps;
  }

  // Drops the slots marked done, keeping the order; rebuilds the segments (a segment
  // left empty goes). Returns the new count.
  std::size_t compact(Worker& w) {
    std::size_t out = 0;
    std::size_t seg_out = 0;
    for (std::size_t g = 0; g < w.segments.size(); ++g) {
      const Segment seg = w.segments[g];
      const std::size_t begin = out;
      for (std::size_t i = seg.begin; i < seg.end; ++i) {
        if (w.done[i] != 0) continue;
        if (out != i) {
          for (std::size_t k = 0; k < cs_; ++k) w.var[k][out] = w.var[k][i];
          w.ret[out] = w.ret[i];
          w.shaping[out] = w.shaping[i];
          w.column[out] = w.column[i];
        }
        ++out;
      }
      if (out == begin) continue;
      w.segments[seg_out] = Segment{seg.policy, begin, out};
      w.finished[seg_out] = w.finished[g];
      ++seg_out;
    }
    w.segments.resize(seg_out);
    w.finished.resize(seg_out);
    return out;
  }

  const policy::PlantSpec& spec_;
  std::shared_ptr<const WorldModel> model_;
  ResolvedSetup r_;
  ThreadPool pool_;
  Starts starts_;
  std::size_t ss_ = 0;
  std::size_t as_ = 0;
  std::size_t cs_ = 0;                // WorldModel::column_state_size()
  std::vector<std::size_t> col_of_;  // state variable -> column variable
  std::size_t shift_ = 0;             // WorldModel::column_shift()
  std::size_t task_columns_ = 0;
  std::size_t capacity_ = 0;
  std::vector<Worker> workers_;
  std::vector<double> returns_;
  std::vector<double> shaping_;  // goal shaping costs, empty when off
  std::vector<unsigned char> success_;
  std::vector<unsigned char> policy_pruned_;  // per policy of the last evaluate()
  std::atomic<std::uint64_t> evaluations_{0};
  std::atomic<std::uint64_t> pruned_{0};
  std::atomic<std::uint64_t> steps_{0};
};

// ---------------------------------------------------------------------------
// Real-plant rollouts
// ---------------------------------------------------------------------------
class RealEngine final : public FitnessEngine {
 public:
  explicit RealEngine(const FitnessSetup& setup)
      : spec_(spec_of(setup.plant)), plant_(plants::make_plant(setup.plant)), r_(resolve(setup)), pool_(r_.threads),
        seed_(setup.seed) {
    starts_ = make_starts(setup, r_, true, plant_.get());
    const plants::PlantInfo& info = plants::plant_info(setup.plant);
    windowed_ = info.history > 1;
    has_goal_ = info.has_goal;
    const std::vector<std::string>& obs = plant_->observation_names();
    // Where each observation goes in the policy input (IB: lag 0 of the window).
    for (const std::string& name : obs) {
      const int idx = spec_.input_index(windowed_ ? name + "@0" : name);
      if (idx < 0) throw std::runtime_error("plant observation '" + name + "' is not a policy input of '" + spec_.name + "'");
      obs_to_input_.push_back(idx);
    }
    for (int w = 0; w < pool_.size(); ++w) {
      Worker wk;
      wk.state = plant_->make_state();
      // (assign, not resize: GCC 12 warns falsely with -Wnull-dereference on the latter)
      wk.inputs.assign(spec_.inputs.size(), 0.0);
      wk.window_next.assign(spec_.inputs.size(), 0.0);
      wk.obs.assign(obs.size(), 0.0);
      wk.action.assign(spec_.actions.size(), 0.0);
      workers_.push_back(std::move(wk));
    }
  }

  const policy::PlantSpec& spec() const override { return spec_; }
  std::uint64_t evaluations() const override { return evaluations_.load(); }
  std::span<const double> rollout_returns() const override { return returns_; }
  std::span<const unsigned char> rollout_success() const override { return success_; }

  using FitnessEngine::evaluate;

  // Scores every policy in full whatever the floors (the contract allows it).
  void evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                std::span<const double> floors) override {
    check_batch(spec_, policies, out);
    check_floors(policies, floors);
    const auto n_states = static_cast<std::size_t>(starts_.n);
    returns_.assign(policies.size() * n_states, 0.0);
    shaping_.assign(policies.size() * n_states, 0.0);
    success_.assign(policies.size() * n_states, 0);
    pool_.run(policies.size() * n_states, [&](std::size_t task, int worker) {
      const std::size_t p = task / n_states;
      const std::size_t s = task % n_states;
      rollout(*policies[p], s, workers_[static_cast<std::size_t>(worker)], returns_[task], shaping_[task], success_[task]);
    });
    reduce(returns_, shaping_, success_, policies.size(), n_states, r_.failure_penalty, out);
    evaluations_ += policies.size();
    steps_ += policies.size() * n_states * static_cast<std::uint64_t>(r_.horizon);
  }
  std::uint64_t model_steps() const override { return steps_.load(); }

 private:
  struct Worker {
    std::unique_ptr<plants::PlantState> state;
    std::vector<double> inputs, window_next, obs, action;
  };

  void rollout(const policy::CompiledPolicy& pol, std::size_t s, Worker& w, double& ret, double& shaping,
               unsigned char& success) const {
    const std::span<const double> full(&starts_.full[s * starts_.full_size], starts_.full_size);
    plant_->set_full_state(*w.state, full, splitmix64(seed_ ^ splitmix64(s + 1)));
    std::copy_n(&starts_.model[s * spec_.inputs.size()], spec_.inputs.size(), w.inputs.begin());
    double discount = 1.0;
    double last_reward = -1.0;
    ret = 0.0;
    shaping = 0.0;
    for (int t = 0; t < r_.horizon; ++t) {
      pol.evaluate(w.inputs, w.action);
      const plants::StepResult res = plant_->step(*w.state, w.action, w.obs);
      if (res.status != plants::StepStatus::kOk) {
        // An action the plant refuses (not finite): the rollout fails. A goal plant
        // pays its worst reward, -1 (and the full shaping weight), at every step left;
        // the IB's costs have no worst, so it scores -inf. Never a success.
        if (!has_goal_) {
          ret = -std::numeric_limits<double>::infinity();
        } else {
          for (int k = t; k < r_.horizon; ++k) {
            ret -= discount;
            shaping += discount * r_.goal_shaping;
            discount *= r_.gamma;
          }
        }
        success = 0;
        return;
      }
      ret += discount * res.reward;
      last_reward = res.reward;
      // Cart-pole observation: theta, theta_dot, rho, rho_dot.
      if (r_.goal_shaping > 0 && res.reward < 0) shaping += discount * r_.goal_shaping * tip_cost(w.obs[0], w.obs[2]);
      discount *= r_.gamma;
      if (windowed_) {
        // Shift the window one lag older, then the new observation at lag 0.
        const auto lag = static_cast<std::ptrdiff_t>(w.obs.size());
        std::copy(w.inputs.begin(), w.inputs.end() - lag, w.window_next.begin() + lag);
        std::swap(w.inputs, w.window_next);
      }
      for (std::size_t j = 0; j < w.obs.size(); ++j) w.inputs[static_cast<std::size_t>(obs_to_input_[j])] = w.obs[j];
    }
    // A goal plant's success: the state reached last is in the goal (its reward is 0).
    success = has_goal_ && last_reward >= 0 ? 1 : 0;
  }

  const policy::PlantSpec& spec_;
  std::unique_ptr<plants::Plant> plant_;
  ResolvedSetup r_;
  ThreadPool pool_;
  std::uint64_t seed_;
  Starts starts_;
  bool windowed_ = false;  // the policy reads a window of observations (the IB's 30 lags)
  bool has_goal_ = false;
  std::vector<int> obs_to_input_;
  std::vector<Worker> workers_;
  std::vector<double> returns_;
  std::vector<double> shaping_;  // goal shaping costs (zeros when off)
  std::vector<unsigned char> success_;
  std::atomic<std::uint64_t> evaluations_{0};
  std::atomic<std::uint64_t> steps_{0};
};

}  // namespace

ResolvedSetup resolve(const FitnessSetup& setup) {
  ResolvedSetup r;
  const plants::PlantInfo& info = plants::plant_info(setup.plant);  // std::invalid_argument naming an unknown one
  r.horizon = setup.horizon > 0 ? setup.horizon : info.horizon;
  r.gamma = setup.gamma > 0 ? setup.gamma : info.gamma;
  if (setup.horizon < 0) throw std::invalid_argument("horizon must be positive, got " + std::to_string(setup.horizon));
  if (!(setup.gamma >= 0 && setup.gamma <= 1)) throw std::invalid_argument("gamma must be in (0, 1], got " + std::to_string(setup.gamma));
  if (setup.n_states <= 0) throw std::invalid_argument("n_states must be positive, got " + std::to_string(setup.n_states));
  r.n_states = setup.n_states;
  if (!(setup.failure_penalty >= 0) || !std::isfinite(setup.failure_penalty)) {
    throw std::invalid_argument("failure_penalty must be >= 0, got " + std::to_string(setup.failure_penalty));
  }
  if (!info.has_goal && setup.failure_penalty != 0) {
    throw std::invalid_argument("failure_penalty: plant '" + setup.plant + "' has no goal to end in");
  }
  r.failure_penalty = setup.failure_penalty;
  if (!(setup.goal_shaping >= 0) || !std::isfinite(setup.goal_shaping)) {
    throw std::invalid_argument("goal_shaping must be >= 0, got " + std::to_string(setup.goal_shaping));
  }
  if (!info.pole_tip && setup.goal_shaping != 0) {
    throw std::invalid_argument("goal_shaping: plant '" + setup.plant + "' has no pole tip to raise");
  }
  r.goal_shaping = setup.goal_shaping;
  if (!(setup.ib_setpoint >= 0 && setup.ib_setpoint <= 100)) {
    throw std::invalid_argument("ib_setpoint must be in [0, 100], got " + std::to_string(setup.ib_setpoint));
  }
  r.threads = setup.threads > 0 ? setup.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  return r;
}

std::unique_ptr<FitnessEngine> make_fitness_engine(const FitnessSetup& setup) {
  (void)is_test(setup);
  if (setup.real || setup.model_path.empty()) return std::make_unique<RealEngine>(setup);
  std::shared_ptr<const WorldModel> model = load_world_model(setup.model_path, setup.plant);
  return make_model_fitness_engine(setup, std::move(model));
}

std::unique_ptr<FitnessEngine> make_model_fitness_engine(const FitnessSetup& setup,
                                                         std::shared_ptr<const WorldModel> model) {
  if (!model) throw std::invalid_argument("make_model_fitness_engine: no model");
  if (model->plant() != setup.plant) {
    throw std::invalid_argument("model is for plant '" + model->plant() + "', setup for '" + setup.plant + "'");
  }
  if (!model->has_column_step()) {
    throw std::invalid_argument("the " + model->plant() + " model has no column step (WorldModel::step_columns)");
  }
  return std::make_unique<ColumnEngine>(setup, std::move(model));
}

std::vector<double> reset_start_states(const std::string& plant, int n, std::uint64_t seed, bool test) {
  const plants::PlantInfo& info = plants::plant_info(plant);
  if (info.evaluation_starts != plants::StartStates::kPlantReset || info.draw_evaluation_start == nullptr) {
    throw std::invalid_argument("plant '" + plant + "' draws its start states from a data set (--data)");
  }
  const std::size_t size = plants::shared_plant(plant).full_state_size();
  // Two fixed streams: "train" and "test" differ in a constant mixed into the seed.
  std::mt19937_64 rng(splitmix64(seed ^ (test ? 0x7465737400000000ULL : 0x747261696E000000ULL)));
  const std::function<double()> draw = [&rng] { return unit(rng); };
  std::vector<double> s(static_cast<std::size_t>(n) * size, 0.0);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) info.draw_evaluation_start(draw, std::span(s).subspan(i * size, size));
  return s;
}

namespace {

// n disjoint rows for train and n for test from `eligible` by a seeded partial shuffle.
std::vector<std::size_t> pick_disjoint(std::vector<std::size_t> eligible, int n, std::uint64_t seed, bool test,
                                       const char* what) {
  const auto need = 2 * static_cast<std::size_t>(n);
  if (eligible.size() < need) {
    throw std::runtime_error("data set has " + std::to_string(eligible.size()) + " " + what + "; " +
                             std::to_string(need) + " are needed for disjoint train and test start states");
  }
  std::mt19937_64 rng(splitmix64(seed ^ 0x6962737461727473ULL));
  // Fisher-Yates with our own index mapping (portable), only as far as needed.
  for (std::size_t i = 0; i < need; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(unit(rng) * static_cast<double>(eligible.size() - i));
    std::swap(eligible[i], eligible[std::min(j, eligible.size() - 1)]);
  }
  const std::size_t off = test ? static_cast<std::size_t>(n) : 0;
  return {eligible.begin() + static_cast<std::ptrdiff_t>(off), eligible.begin() + static_cast<std::ptrdiff_t>(off + static_cast<std::size_t>(n))};
}

}  // namespace

StateSet parse_state_set(const std::string& name) {
  if (name == "train") return StateSet::kTrain;
  if (name == "test") return StateSet::kTest;
  throw std::invalid_argument("states: '" + name + "' is neither train nor test");
}

const char* state_set_name(StateSet set) { return set == StateSet::kTest ? "test" : "train"; }

IbStarts parse_ib_starts(const std::string& name) {
  if (name == "window") return IbStarts::kWindow;
  if (name == "reset") return IbStarts::kReset;
  if (name == "mixed") return IbStarts::kMixed;
  if (name == "live") return IbStarts::kLive;
  throw std::invalid_argument("ib_starts: '" + name + "' is not one of window, reset, mixed, live");
}

const char* ib_starts_name(IbStarts starts) {
  switch (starts) {
    case IbStarts::kWindow: return "window";
    case IbStarts::kReset: return "reset";
    case IbStarts::kMixed: return "mixed";
    case IbStarts::kLive: return "live";
  }
  return "window";
}

IbLiveStarts ib_live_starts(double setpoint, int n, std::uint64_t seed, bool test) {
  const std::unique_ptr<plants::Plant> plant = plants::make_ib_plant(plants::IbConfig{setpoint, true});
  const std::unique_ptr<plants::PlantState> state = plant->make_state();
  IbLiveStarts out;
  out.full_size = plant->full_state_size();
  const auto count = static_cast<std::size_t>(std::max(n, 0));
  out.windows.resize(count * kIbWindow);
  out.full.resize(count * out.full_size);
  out.seeds.resize(count);
  std::vector<double> obs(plant->observation_names().size());
  for (std::size_t i = 0; i < count; ++i) {
    // The train and test sets draw from two streams, as the cart-pole's start states.
    out.seeds[i] = splitmix64(splitmix64(seed ^ (test ? 0x6c69766574657374ULL : 0x6c69766574726e00ULL)) ^ splitmix64(i + 1));
    plant->reset(*state, out.seeds[i]);
    plant->observe(*state, obs);
    // A new episode's window is its first observation at every lag (the controller's
    // padding, and ib_window's for a trajectory's first row).
    for (int k = 0; k < kIbHistory; ++k) {
      std::copy(obs.begin(), obs.end(), &out.windows[i * kIbWindow + static_cast<std::size_t>(k) * kIbObs]);
    }
    plant->get_full_state(*state, std::span<double>(&out.full[i * out.full_size], out.full_size));
  }
  return out;
}

std::vector<std::size_t> ib_start_rows(const plants::Dataset& data, int n, std::uint64_t seed, bool test,
                                       IbStarts starts) {
  if (starts == IbStarts::kLive) throw std::invalid_argument("ib_starts 'live' are the plant's reset states, not data-set rows");
  std::vector<std::size_t> windowed, resets;
  for (const TrajectoryRange& t : trajectories(data)) {
    if (t.end > t.begin) resets.push_back(t.begin);
    for (std::size_t r = t.begin + kIbHistory - 1; r < t.end; ++r) windowed.push_back(r);
  }
  if (starts == IbStarts::kWindow) return pick_disjoint(std::move(windowed), n, seed, test, "rows with a full 30-step history");
  if (starts == IbStarts::kReset) return pick_disjoint(std::move(resets), n, seed, test, "trajectories (reset start states)");
  const int n_reset = (n + 1) / 2;
  std::vector<std::size_t> rows = pick_disjoint(std::move(resets), n_reset, seed, test, "trajectories (reset start states)");
  const std::vector<std::size_t> rest =
      pick_disjoint(std::move(windowed), n - n_reset, seed, test, "rows with a full 30-step history");
  rows.insert(rows.end(), rest.begin(), rest.end());
  return rows;
}

// ---------------------------------------------------------------------------
// PSO-P
// ---------------------------------------------------------------------------
ActionSequenceEvaluator::ActionSequenceEvaluator(std::shared_ptr<const WorldModel> model, int max_sequences, int horizon,
                                                 double gamma)
    : model_(std::move(model)), capacity_(max_sequences), horizon_(horizon), gamma_(gamma) {
  if (!model_) throw std::invalid_argument("ActionSequenceEvaluator: no model");
  if (max_sequences <= 0 || horizon <= 0) throw std::invalid_argument("ActionSequenceEvaluator: max_sequences and horizon must be positive");
  ws_ = model_->make_workspace(capacity_);
  const auto cap = static_cast<std::size_t>(capacity_);
  cur_.resize(cap * model_->state_size());
  next_.resize(cur_.size());
  act_.resize(cap * model_->action_size());
  reward_.resize(cap);
}

void ActionSequenceEvaluator::evaluate(std::span<const double> start_state, std::span<const double> actions,
                                       std::span<double> returns) {
  const std::size_t ss = model_->state_size();
  const std::size_t as = model_->action_size();
  const std::size_t n = returns.size();
  const auto h = static_cast<std::size_t>(horizon_);
  if (start_state.size() != ss) throw std::invalid_argument("start state has " + std::to_string(start_state.size()) + " values, expected " + std::to_string(ss));
  if (n > static_cast<std::size_t>(capacity_)) throw std::invalid_argument("more sequences than max_sequences");
  if (actions.size() != n * h * as) throw std::invalid_argument("actions has " + std::to_string(actions.size()) + " values, expected n x horizon x action_size = " + std::to_string(n * h * as));
  for (std::size_t i = 0; i < n; ++i) std::copy(start_state.begin(), start_state.end(), cur_.begin() + static_cast<std::ptrdiff_t>(i * ss));
  std::fill(returns.begin(), returns.end(), 0.0);
  double discount = 1.0;
  for (std::size_t k = 0; k < h; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < as; ++j) act_[i * as + j] = actions[(i * h + k) * as + j];
    }
    model_->step(*ws_, static_cast<int>(n), cur_.data(), act_.data(), next_.data(), reward_.data());
    for (std::size_t i = 0; i < n; ++i) returns[i] += discount * reward_[i];
    discount *= gamma_;
    std::swap(cur_, next_);
  }
}

void rollout_action_sequences(std::shared_ptr<const WorldModel> model, std::span<const double> start_state, int n,
                              int horizon, double gamma, std::span<const double> actions, std::span<double> returns) {
  ActionSequenceEvaluator ev(std::move(model), n, horizon, gamma);
  ev.evaluate(start_state, actions, returns.first(static_cast<std::size_t>(n)));
}

}  // namespace fuzzyrl::trainer
