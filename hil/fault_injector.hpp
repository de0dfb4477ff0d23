#pragma once
// FaultInjector: the stage between a plant node and the network that makes the link
// misbehave on purpose (issue 8, "Fault injection"): dropped, delayed (with jitter),
// duplicated and reordered samples, a stuck sensor and NaN readings.
//
// Every sample submitted is accounted for: it is either dropped (counted) or released
// exactly once, plus any duplicates (counted). So a recording made of the release
// callbacks plus the drop counter loses nothing.
//
// Each fault is active in a window of plant steps [from_step, until_step) with a
// probability per sample (`rate`; the stuck sensor ignores it: it holds the values of
// the last sample before the window for the whole window). Randomness comes from one
// generator seeded from FaultConfig::seed, so a run with the same seed injects the
// same faults.
//
// Thread contract: not thread-safe; one thread (the plant node's loop) owns it.
// submit()/release_due() allocate only when the pending queue grows; not meant for an
// RT thread.
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "idl/fuzzyrl.h"

namespace fuzzyrl::hil {

struct FaultWindow {
  double rate = 0.0;  // probability per sample in [0, 1]
  std::uint64_t from_step = 0;
  std::uint64_t until_step = std::numeric_limits<std::uint64_t>::max();
  bool covers(std::uint64_t step) const { return step >= from_step && step < until_step; }
};

struct FaultConfig {
  FaultWindow drop;
  FaultWindow duplicate;
  FaultWindow reorder;    // the sample is held back by reorder_delay_s, so later ones overtake it
  FaultWindow nan;        // every value becomes NaN
  FaultWindow stuck;      // rate unused: active means the whole window
  bool stuck_enabled = false;
  double delay_s = 0.0;   // added to every sample
  double jitter_s = 0.0;  // plus uniform [0, jitter_s)
  double reorder_delay_s = 0.0;
  std::uint64_t seed = 1;

  bool any() const;
  // Throws std::invalid_argument naming the field when a rate is outside [0, 1] or a
  // time is negative or not finite.
  void validate() const;
};

// What happened to one submitted sample (bit set).
enum FaultEvent : unsigned {
  kEventNone = 0,
  kEventDropped = 1u << 0,
  kEventDuplicated = 1u << 1,
  kEventReordered = 1u << 2,
  kEventNan = 1u << 3,
  kEventStuck = 1u << 4,
  kEventDelayed = 1u << 5,
};
// "dropped|nan", "" for none.
std::string describe_events(unsigned events);

struct FaultCounters {
  std::uint64_t submitted = 0;
  std::uint64_t released = 0;    // samples written to the network (duplicates included)
  std::uint64_t dropped = 0;
  std::uint64_t duplicated = 0;  // extra copies released
  std::uint64_t reordered = 0;
  std::uint64_t nan = 0;
  std::uint64_t stuck = 0;
  std::uint64_t delayed = 0;
};

class FaultInjector {
 public:
  // A released sample: what goes on the wire, with the events that shaped it.
  using Release = std::function<void(const msg::Observation& sample, unsigned events, bool duplicate)>;

  explicit FaultInjector(const FaultConfig& config);

  // Takes sample `obs` produced at plant step `step` and time `now_ns`
  // (CLOCK_MONOTONIC); returns its events. A dropped sample is never released.
  // Samples with no delay are released by the next release_due(now_ns).
  unsigned submit(const msg::Observation& obs, std::uint64_t step, std::int64_t now_ns);

  // Releases every pending sample due at `now_ns`, oldest release time first.
  void release_due(std::int64_t now_ns, const Release& release);
  // Releases everything still pending (end of a run), so nothing is lost.
  void flush(const Release& release);

  // Earliest release time pending, or INT64_MAX.
  std::int64_t next_release_ns() const;
  bool pending() const { return !pending_.empty(); }
  const FaultCounters& counters() const { return counters_; }
  const FaultConfig& config() const { return config_; }

 private:
  struct Pending {
    msg::Observation sample;
    std::int64_t release_ns;
    std::uint64_t order;  // submission order breaks ties, so equal times keep order
    unsigned events;
    bool duplicate;
  };
  bool draw(const FaultWindow& w, std::uint64_t step);
  void release_one(std::size_t index, const Release& release);

  FaultConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::vector<Pending> pending_;
  std::uint64_t order_ = 0;
  FaultCounters counters_;
  bool have_last_values_ = false;
  msg::Observation last_good_;  // last sample before a stuck window
};

}  // namespace fuzzyrl::hil
