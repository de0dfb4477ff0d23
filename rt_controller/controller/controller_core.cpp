#include "rt_controller/controller/controller_core.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fuzzyrl::controller {
namespace {

std::size_t checked_history(const CoreOptions& o) {
  if (o.spec == nullptr) throw std::invalid_argument("controller core: no plant spec given");
  const std::size_t history = o.history == 0 ? static_cast<std::size_t>(o.spec->history) : o.history;
  if (o.observation_values == 0 || o.observation_values > kMaxObservationValues) {
    throw std::invalid_argument("controller core: observation_values must be in 1.." +
                                std::to_string(kMaxObservationValues) + ", got " +
                                std::to_string(o.observation_values));
  }
  if (history == 0 || history * o.observation_values > o.spec->inputs.size()) {
    throw std::invalid_argument("controller core: history " + std::to_string(history) +
                                " steps x " + std::to_string(o.observation_values) +
                                " values exceeds the " + std::to_string(o.spec->inputs.size()) +
                                " inputs of plant '" + o.spec->name + "'");
  }
  return history;
}

}  // namespace

ControllerCore::ControllerCore(CoreOptions options)
    : options_(std::move(options)),
      action_count_(0),
      watchdog_ns_(0),
      window_(options_.observation_values, checked_history(options_), options_.spec->inputs.size()) {
  action_count_ = options_.spec->actions.size();
  if (action_count_ == 0 || action_count_ > kMaxActionValues) {
    throw std::invalid_argument("controller core: plant '" + options_.spec->name + "' has " +
                                std::to_string(action_count_) + " actions, at most " +
                                std::to_string(kMaxActionValues) + " are supported");
  }
  if (options_.period_ns <= 0) throw std::invalid_argument("controller core: period_ns must be > 0");
  if (options_.watchdog_periods < 1) {
    throw std::invalid_argument("controller core: watchdog_periods must be >= 1, got " +
                                std::to_string(options_.watchdog_periods));
  }
  if (!options_.safe_action.empty() && options_.safe_action.size() != action_count_) {
    throw std::invalid_argument("controller core: safe_action has " + std::to_string(options_.safe_action.size()) +
                                " values, plant '" + options_.spec->name + "' has " +
                                std::to_string(action_count_) + " actions");
  }
  for (std::size_t i = 0; i < options_.safe_action.size(); ++i) {
    const auto& range = options_.spec->actions[i];
    const double v = options_.safe_action[i];
    if (!std::isfinite(v) || v < range.low || v > range.high) {
      throw std::invalid_argument("controller core: safe_action[" + std::to_string(i) + "] = " +
                                  std::to_string(v) + " is outside " + range.name + " range [" +
                                  std::to_string(range.low) + ", " + std::to_string(range.high) + "]");
    }
    safe_action_[i] = v;
  }
  if (options_.bumpless_max_step < 0.0 || !std::isfinite(options_.bumpless_max_step)) {
    throw std::invalid_argument("controller core: bumpless_max_step must be finite and >= 0");
  }
  watchdog_ns_ = options_.period_ns * options_.watchdog_periods;
  for (std::size_t i = 0; i < action_count_; ++i) {
    const auto& range = options_.spec->actions[i];
    limit_margin_[i] = 1e-3 * (range.high - range.low);
  }
}

bool ControllerCore::cycle(std::int64_t now_ns) noexcept {
  // Cycle boundary: the only place the active policy changes.
  if (slot_.take_up()) {
    const ActivePolicy* p = slot_.active();
    counters_.swaps.fetch_add(1, std::memory_order_relaxed);
    counters_.active_version.store(p->version, std::memory_order_relaxed);
    counters_.last_swap_version.store(p->version, std::memory_order_relaxed);
    counters_.last_swap_ns.store(now_ns, std::memory_order_relaxed);
    if (options_.bumpless_max_step > 0.0 && have_previous_action_) bumpless_remaining_ = options_.bumpless_actions;
  }
  const ActivePolicy* active = slot_.active();
  update_shadow_slot(now_ns);

  // A new sample is a new (episode, seq) pair; the buffer's own "new" flag alone
  // would also count a re-sent sample.
  const ObservationSample& obs = latest_.read_latest();
  const bool new_sample = obs.valid && (!seen_sample_ || obs.seq != last_seq_ || obs.episode != last_episode_);
  bool fresh = false;
  if (new_sample) {
    fresh = accept_observation(obs);
    seen_sample_ = true;
    last_seq_ = obs.seq;
    last_episode_ = obs.episode;
    if (fresh) {
      have_valid_ = true;
      last_valid_ns_ = now_ns;
    }
  }

  // Watchdog: stale data or no policy means HOLD; fresh data resumes by itself.
  const bool stale = !have_valid_ || now_ns - last_valid_ns_ > watchdog_ns_;
  const State next = !seen_sample_ ? State::kStarting : ((stale || active == nullptr) ? State::kHold : State::kRunning);
  const bool entered_hold = next == State::kHold && state_ != State::kHold;
  if (entered_hold) counters_.hold_entries.fetch_add(1, std::memory_order_relaxed);
  if (next == State::kHold) counters_.stale_cycles.fetch_add(1, std::memory_order_relaxed);
  state_ = next;
  counters_.state.store(static_cast<std::uint8_t>(next), std::memory_order_relaxed);
  counters_.cycles.fetch_add(1, std::memory_order_relaxed);

  // One answer per new observation (a lockstep plant waits for it); in HOLD every
  // new sample, valid or not, is answered with the safe action.
  const bool publish = seen_sample_ && (options_.publish_every_cycle || entered_hold ||
                                        (new_sample && (fresh || next == State::kHold)));
  if (!publish) return false;

  if (next == State::kRunning) {
    if (evaluate_policy(*active)) {
      apply_bumpless_limit();
      push_action(obs, now_ns, active->version, false);
      evaluate_shadow();  // after the action is on its way: the shadow never delays it
      return true;
    }
    counters_.invalid_actions.fetch_add(1, std::memory_order_relaxed);
  }
  set_safe_action();
  push_action(obs, now_ns, 0, true);
  return true;
}

bool ControllerCore::accept_observation(const ObservationSample& obs) noexcept {
  const std::size_t n = options_.observation_values;
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(obs.values[j])) {
      counters_.invalid_observations.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  // A new episode has no history: lags must not reach into the previous one.
  if (have_valid_ && obs.episode != last_episode_) window_.reset();
  window_.push(std::span<const double>(obs.values.data(), n));
  return true;
}

bool ControllerCore::evaluate_policy(const ActivePolicy& active) noexcept {
  active.compiled.evaluate(window_.inputs(), std::span<double>(action_.data(), action_count_));
  for (std::size_t i = 0; i < action_count_; ++i) {
    if (!std::isfinite(action_[i])) return false;
  }
  return true;
}

void ControllerCore::set_safe_action() noexcept { action_ = safe_action_; }

void ControllerCore::update_shadow_slot(std::int64_t now_ns) noexcept {
  if (shadow_slot_.take_up()) {
    counters_.shadow_version.store(shadow_slot_.active()->version, std::memory_order_relaxed);
    counters_.shadow_since_ns.store(now_ns, std::memory_order_relaxed);
    counters_.shadow_cycles.store(0, std::memory_order_relaxed);
    counters_.shadow_nonfinite.store(0, std::memory_order_relaxed);
  }
  const ActivePolicy* shadow = shadow_slot_.active();
  const ActivePolicy* active = slot_.active();
  if (shadow == nullptr || active == nullptr || shadow->version > active->version) return;
  // The active policy reached the shadow's version: promoted (equal) or overtaken.
  const bool promoted = shadow->version == active->version;
  if (!shadow_slot_.retire_active()) return;  // retire ring full: next cycle
  if (promoted) counters_.shadow_promotions.fetch_add(1, std::memory_order_relaxed);
  counters_.shadow_version.store(0, std::memory_order_relaxed);
}

void ControllerCore::evaluate_shadow() noexcept {
  const ActivePolicy* shadow = shadow_slot_.active();
  if (shadow == nullptr) return;
  const std::int64_t start = options_.clock_ns != nullptr ? options_.clock_ns() : 0;
  shadow->compiled.evaluate(window_.inputs(), std::span<double>(shadow_action_.data(), action_count_));
  const std::int64_t end = options_.clock_ns != nullptr ? options_.clock_ns() : 0;
  ShadowRecord r;
  r.version = shadow->version;
  r.exec_ns = end - start;
  for (std::size_t i = 0; i < action_count_; ++i) {
    const double v = shadow_action_[i];
    if (!std::isfinite(v)) {
      r.nonfinite = true;
      continue;
    }
    r.diff = std::max(r.diff, std::abs(v - action_[i]));
    const auto& range = options_.spec->actions[i];
    if (v <= range.low + limit_margin_[i] || v >= range.high - limit_margin_[i]) r.at_limit = true;
  }
  if (r.nonfinite) {
    r.diff = 0.0;
    counters_.shadow_nonfinite.fetch_add(1, std::memory_order_relaxed);
  }
  counters_.shadow_cycles.fetch_add(1, std::memory_order_relaxed);
  if (!shadow_records_.try_push(r)) counters_.shadow_records_dropped.fetch_add(1, std::memory_order_relaxed);
}

void ControllerCore::apply_bumpless_limit() noexcept {
  if (bumpless_remaining_ <= 0) return;
  --bumpless_remaining_;
  const double step = options_.bumpless_max_step;
  for (std::size_t i = 0; i < action_count_; ++i) {
    action_[i] = std::clamp(action_[i], previous_action_[i] - step, previous_action_[i] + step);
  }
}

void ControllerCore::push_action(const ObservationSample& obs, std::int64_t now_ns, std::uint64_t version,
                                 bool hold) noexcept {
  ActionSample a;
  a.obs_seq = obs.seq;
  a.obs_stamp_ns = obs.stamp_ns;
  a.obs_received_ns = obs.received_ns;
  a.cycle_wake_ns = now_ns;
  a.stamp_ns = now_ns;
  a.policy_version = version;
  a.hold = hold;
  a.n_values = static_cast<std::uint32_t>(action_count_);
  a.values = action_;
  previous_action_ = action_;
  have_previous_action_ = true;
  if (!actions_.try_push(a)) {
    counters_.actions_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Wake the writer: an atomic increment, plus a FUTEX_WAKE only if it sleeps.
  action_signal_.fetch_add(1, std::memory_order_release);
  action_signal_.notify_one();
}

std::uint32_t ControllerCore::wait_action(std::uint32_t seen) const noexcept {
  action_signal_.wait(seen, std::memory_order_acquire);
  return action_signal_.load(std::memory_order_acquire);
}

void ControllerCore::wake_writer() noexcept {
  action_signal_.fetch_add(1, std::memory_order_release);
  action_signal_.notify_all();
}

}  // namespace fuzzyrl::controller
