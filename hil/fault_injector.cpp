#include "hil/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fuzzyrl::hil {

bool FaultConfig::any() const {
  return drop.rate > 0 || duplicate.rate > 0 || reorder.rate > 0 || nan.rate > 0 || stuck_enabled ||
         delay_s > 0 || jitter_s > 0;
}

void FaultConfig::validate() const {
  auto rate = [](const FaultWindow& w, const char* name) {
    if (!(w.rate >= 0.0 && w.rate <= 1.0)) {
      throw std::invalid_argument(std::string("faults.") + name + ".rate must be in [0, 1], got " +
                                  std::to_string(w.rate));
    }
    if (w.from_step > w.until_step) {
      throw std::invalid_argument(std::string("faults.") + name + ": from_step " + std::to_string(w.from_step) +
                                  " is after until_step " + std::to_string(w.until_step));
    }
  };
  rate(drop, "drop");
  rate(duplicate, "duplicate");
  rate(reorder, "reorder");
  rate(nan, "nan");
  rate(stuck, "stuck");
  auto time = [](double t, const char* name) {
    if (!std::isfinite(t) || t < 0.0) {
      throw std::invalid_argument(std::string("faults.") + name + " must be a finite time >= 0 s, got " +
                                  std::to_string(t));
    }
  };
  time(delay_s, "delay_s");
  time(jitter_s, "jitter_s");
  time(reorder_delay_s, "reorder_delay_s");
}

std::string describe_events(unsigned events) {
  static const std::pair<unsigned, const char*> kNames[] = {
      {kEventDropped, "dropped"}, {kEventDuplicated, "duplicated"}, {kEventReordered, "reordered"},
      {kEventNan, "nan"},         {kEventStuck, "stuck"},           {kEventDelayed, "delayed"}};
  std::string out;
  for (const auto& [bit, name] : kNames) {
    if ((events & bit) == 0) continue;
    if (!out.empty()) out += '|';
    out += name;
  }
  return out;
}

FaultInjector::FaultInjector(const FaultConfig& config) : config_(config), rng_(config.seed) {
  config_.validate();
}

bool FaultInjector::draw(const FaultWindow& w, std::uint64_t step) {
  // Always draw inside a window, so the random stream does not depend on which
  // faults happened to fire before.
  if (!w.covers(step) || w.rate <= 0.0) return false;
  return unit_(rng_) < w.rate;
}

unsigned FaultInjector::submit(const msg::Observation& obs, std::uint64_t step, std::int64_t now_ns) {
  ++counters_.submitted;
  unsigned events = kEventNone;
  msg::Observation sample = obs;

  const bool stuck = config_.stuck_enabled && config_.stuck.covers(step);
  if (stuck && have_last_values_) {
    sample.values(last_good_.values());
    events |= kEventStuck;
    ++counters_.stuck;
  } else if (!stuck) {
    last_good_ = obs;
    have_last_values_ = true;
  }
  if (draw(config_.nan, step)) {
    for (std::uint32_t i = 0; i < sample.n_values(); ++i) sample.values()[i] = std::nan("");
    events |= kEventNan;
    ++counters_.nan;
  }
  if (draw(config_.drop, step)) {
    ++counters_.dropped;
    return events | kEventDropped;
  }

  double delay = config_.delay_s;
  if (config_.jitter_s > 0.0) delay += config_.jitter_s * unit_(rng_);
  if (draw(config_.reorder, step)) {
    delay += config_.reorder_delay_s;
    events |= kEventReordered;
    ++counters_.reordered;
  }
  if (delay > 0.0) {
    events |= kEventDelayed;
    ++counters_.delayed;
  }
  const bool duplicate = draw(config_.duplicate, step);
  if (duplicate) {
    events |= kEventDuplicated;
    ++counters_.duplicated;
  }
  const auto release_ns = now_ns + static_cast<std::int64_t>(std::llround(delay * 1e9));
  pending_.push_back({sample, release_ns, order_++, events, false});
  // The copy follows right behind the original.
  if (duplicate) pending_.push_back({sample, release_ns, order_++, events, true});
  return events;
}

std::int64_t FaultInjector::next_release_ns() const {
  std::int64_t t = std::numeric_limits<std::int64_t>::max();
  for (const auto& p : pending_) t = std::min(t, p.release_ns);
  return t;
}

void FaultInjector::release_one(std::size_t index, const Release& release) {
  const Pending p = pending_[index];
  pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(index));
  ++counters_.released;
  release(p.sample, p.events, p.duplicate);
}

void FaultInjector::release_due(std::int64_t now_ns, const Release& release) {
  for (;;) {
    // The queue is a handful of samples long: a linear scan for the earliest is enough.
    std::size_t best = pending_.size();
    for (std::size_t i = 0; i < pending_.size(); ++i) {
      const auto& p = pending_[i];
      if (p.release_ns > now_ns) continue;
      if (best == pending_.size() || p.release_ns < pending_[best].release_ns ||
          (p.release_ns == pending_[best].release_ns && p.order < pending_[best].order)) {
        best = i;
      }
    }
    if (best == pending_.size()) return;
    release_one(best, release);
  }
}

void FaultInjector::flush(const Release& release) { release_due(std::numeric_limits<std::int64_t>::max(), release); }

}  // namespace fuzzyrl::hil
