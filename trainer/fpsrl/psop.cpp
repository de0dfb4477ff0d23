// PSO-P labelling: one open-loop swarm per sampled data-set state (see psop.hpp).
#include "trainer/fpsrl/psop.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "plants/random.hpp"
#include "rt_controller/policy/policy.hpp"
#include "trainer/pso/pso.hpp"

namespace fuzzyrl::trainer {
namespace {

using plants::splitmix64;

struct Candidate {
  std::size_t row;
  std::size_t traj_begin;
};

// Rows whose history window is complete, then a seeded partial Fisher-Yates draw.
std::vector<Candidate> sample_rows(const plants::Dataset& data, std::size_t history, std::size_t count,
                                   std::uint64_t seed) {
  std::vector<Candidate> all;
  for (const TrajectoryRange& t : trajectories(data)) {
    for (std::size_t r = t.begin + history - 1; r < t.end; ++r) all.push_back({r, t.begin});
  }
  if (all.size() < count) {
    throw std::invalid_argument("psop: the data set has " + std::to_string(all.size()) +
                                " rows with a complete history window; " + std::to_string(count) + " states requested");
  }
  std::uint64_t state = splitmix64(seed ^ 0x5053'4F50ULL);
  for (std::size_t i = 0; i < count; ++i) {
    state = splitmix64(state);
    const std::size_t j = i + static_cast<std::size_t>(state % (all.size() - i));
    std::swap(all[i], all[j]);
  }
  all.resize(count);
  return all;
}

void check_config(const PsopConfig& c) {
  if (c.states == 0) throw std::invalid_argument("psop: states must be at least 1");
  if (c.horizon < 1) throw std::invalid_argument("psop: horizon must be at least 1, got " + std::to_string(c.horizon));
  if (!(c.gamma > 0.0 && c.gamma <= 1.0)) throw std::invalid_argument("psop: gamma must be in (0, 1]");
  if (c.particles == 0 || c.iterations == 0) throw std::invalid_argument("psop: particles and iterations must be >= 1");
}

// Rolls the whole swarm's sequences out from one start state: the batch fitness.
class SequenceRollout {
 public:
  SequenceRollout(const WorldModel& model, const PsopConfig& config)
      : model_(model),
        config_(config),
        ws_(model.make_workspace(static_cast<int>(config.particles))),
        s_(model.state_size()),
        a_(model.action_size()),
        cur_(config.particles * s_),
        next_(config.particles * s_),
        act_(config.particles * a_),
        rew_(config.particles) {}

  void set_start(const double* state) { start_.assign(state, state + s_); }

  void operator()(std::span<const double> positions, std::span<double> fitness) {
    const std::size_t n = fitness.size();
    const std::size_t dim = static_cast<std::size_t>(config_.horizon) * a_;
    for (std::size_t i = 0; i < n; ++i) std::copy(start_.begin(), start_.end(), cur_.begin() + static_cast<std::ptrdiff_t>(i * s_));
    std::fill(fitness.begin(), fitness.end(), 0.0);
    double discount = 1.0;
    for (int k = 0; k < config_.horizon; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < a_; ++j) act_[i * a_ + j] = positions[i * dim + static_cast<std::size_t>(k) * a_ + j];
      }
      model_.step(*ws_, static_cast<int>(n), cur_.data(), act_.data(), next_.data(), rew_.data());
      for (std::size_t i = 0; i < n; ++i) fitness[i] += discount * rew_[i];
      discount *= config_.gamma;
      cur_.swap(next_);
    }
    steps_ += n * static_cast<std::uint64_t>(config_.horizon);
  }

  std::uint64_t steps() const { return steps_; }

 private:
  const WorldModel& model_;
  const PsopConfig& config_;
  std::unique_ptr<ModelWorkspace> ws_;
  std::size_t s_, a_;
  std::vector<double> start_, cur_, next_, act_, rew_;
  std::uint64_t steps_ = 0;
};

}  // namespace

void dataset_state(const WorldModel& model, const plants::Dataset& data, std::size_t row, std::size_t traj_begin,
                   double* out) {
  model_state_of_row(model.plant(), data, row, traj_begin, out);
}

PsopLabels psop_label(const WorldModel& model, const plants::Dataset& data, const PsopConfig& config,
                      const std::function<void(std::size_t, std::size_t)>& progress) {
  check_config(config);
  const policy::PlantSpec* spec = policy::find_plant_spec(model.plant());
  if (spec == nullptr) throw std::invalid_argument("psop: no plant spec for '" + model.plant() + "'");
  if (data.plant != model.plant()) {
    throw std::invalid_argument("psop: data set is for '" + data.plant + "', model for '" + model.plant() + "'");
  }
  const auto start_time = std::chrono::steady_clock::now();
  const std::vector<Candidate> rows =
      sample_rows(data, static_cast<std::size_t>(spec->history), config.states, config.seed);

  PsopLabels out;
  out.state_size = model.state_size();
  out.action_size = model.action_size();
  const std::size_t n = rows.size();
  out.rows.resize(n);
  out.states.resize(n * out.state_size);
  out.actions.resize(n * out.action_size);
  out.returns.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    out.rows[j] = rows[j].row;
    dataset_state(model, data, rows[j].row, rows[j].traj_begin, &out.states[j * out.state_size]);
  }

  // The box: each planned action within its range, for every step of the horizon.
  PsoBounds bounds;
  for (int k = 0; k < config.horizon; ++k) {
    for (const policy::ActionSpec& a : spec->actions) {
      bounds.low.push_back(a.low);
      bounds.high.push_back(a.high);
    }
  }

  std::atomic<std::size_t> next{0};
  std::atomic<std::uint64_t> steps{0};
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto worker = [&] {
    SequenceRollout rollout(model, config);
    while (true) {
      const std::size_t j = next.fetch_add(1);
      if (j >= n) break;
      rollout.set_start(&out.states[j * out.state_size]);
      PsoConfig pso;
      pso.particles = config.particles;
      pso.max_iterations = config.iterations;
      pso.seed = splitmix64(config.seed ^ splitmix64(j + 1));
      const PsoResult r = pso_maximize(
          bounds, [&rollout](std::span<const double> x, std::span<double> f) { rollout(x, f); }, pso);
      std::copy_n(r.best_position.begin(), out.action_size, out.actions.begin() + static_cast<std::ptrdiff_t>(j * out.action_size));
      out.returns[j] = r.best_fitness;
      if (progress) {
        std::lock_guard lock(progress_mutex);
        progress(++done, n);
      }
    }
    steps += rollout.steps();
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min<std::size_t>(n, config.threads > 0 ? static_cast<std::size_t>(config.threads) : hw);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  out.model_steps = steps.load();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return out;
}

}  // namespace fuzzyrl::trainer
