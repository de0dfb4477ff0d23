#pragma once
// The trainer node's view of the live system over DDS (LiveLink) and the data set it
// records from it (write_transitions).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "idl/dds_endpoints.hpp"
#include "idl/shadow_gate.hpp"
#include "idl/topics.hpp"
#include "plants/plant.hpp"
#include "rt_controller/policy/policy.hpp"
#include "trainer/node/live_tracker.hpp"
#include "trainer/node/policy_publisher.hpp"

namespace fuzzyrl::trainer {

struct ObsRecord {
  std::uint64_t episode;
  std::vector<double> values;
  double reward;
};
struct ActRecord {
  std::vector<double> values;
  std::uint64_t version;
  bool hold;
};

// The node's DDS side: policy writer, status reader, policy reader (what is live
// before we publish), observation/action readers for recording and the live figures.
//
// Thread contract: the DDS listeners and the node's thread share it under one mutex;
// not real-time safe.
class LiveLink {
 public:
  // Every observation and action feeds the LiveTracker; while set_recording(true)
  // they are also kept for the data set.
  // `stopped` ends its waits early (the node's stop request).
  LiveLink(int domain, const std::string& plant, std::function<bool()> stopped)
      : node_(domain, "fuzzyrl-trainer", dds::Role::kTrainer), deploy_(node_, plant, std::move(stopped)) {
    node_.make_reader<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyReader, [this](const msg::Policy& p) {
      std::lock_guard lock(mutex_);
      if (!published_any_) latest_policy_ = p;
    });
    node_.make_reader<msg::Observation>(
        dds::observation_topic(plant), dds::qos::kObservationRecorder, [this](const msg::Observation& o) {
          std::lock_guard lock(mutex_);
          ++received_;
          live_.on_observation(o.seq(), o.episode(), o.reward());
          if (!recording_.load()) return;
          obs_[o.seq()] = {
              o.episode(),
              std::vector<double>(o.values().begin(),
                                  o.values().begin() + std::min<std::size_t>(o.n_values(), o.values().size())),
              o.reward()};
        });
    node_.make_reader<msg::Action>(dds::action_topic(plant), dds::qos::kActionRecorder, [this](const msg::Action& a) {
      std::lock_guard lock(mutex_);
      live_.on_action(a.obs_seq(), a.policy_version());
      if (!recording_.load()) return;
      // The first answer to an observation is the one the plant took.
      acts_.emplace(
          a.obs_seq(),
          ActRecord{std::vector<double>(a.values().begin(),
                                        a.values().begin() + std::min<std::size_t>(a.n_values(), a.values().size())),
                    a.policy_version(), a.hold()});
    });
  }

  bool wait_controller(double timeout_s) { return deploy_.wait_controller(timeout_s); }
  bool wait_first_status(double timeout_s) { return deploy_.wait_first_status(timeout_s); }
  std::optional<msg::ControllerStatus> status() { return deploy_.status(); }
  std::optional<msg::Policy> latest_policy() {
    std::lock_guard lock(mutex_);
    return latest_policy_;
  }

  void publish(const policy::Policy& p) {
    mark_published();
    deploy_.publish(p);
  }
  dds::ShadowGate run_shadow(const policy::Policy& p, const dds::ShadowCriteria& criteria) {
    mark_published();
    return deploy_.run_shadow(p, criteria);
  }
  // "live", "rejected: reason" or "unconfirmed: ..." once the status settles.
  std::string confirm(std::uint64_t version, double timeout_s) { return deploy_.confirm(version, timeout_s); }

  void set_recording(bool on) { recording_.store(on); }
  void take(std::map<std::uint64_t, ObsRecord>& obs, std::map<std::uint64_t, ActRecord>& acts) {
    std::lock_guard lock(mutex_);
    obs.swap(obs_);
    acts.swap(acts_);
  }
  // Observations received since the start, recorded or not.
  std::uint64_t observations_received() const { return received_.load(); }
  std::size_t observations() {
    std::lock_guard lock(mutex_);
    return obs_.size();
  }
  std::map<std::uint64_t, LiveTracker::Stats> live_stats() {
    std::lock_guard lock(mutex_);
    return live_.stats();
  }

 private:
  void mark_published() {
    std::lock_guard lock(mutex_);
    published_any_ = true;
  }

  std::mutex mutex_;
  std::optional<msg::Policy> latest_policy_;
  bool published_any_ = false;
  std::atomic<bool> recording_{false};
  std::atomic<std::uint64_t> received_{0};
  LiveTracker live_;
  std::map<std::uint64_t, ObsRecord> obs_;
  std::map<std::uint64_t, ActRecord> acts_;
  dds::DdsNode node_;  // after the state its listeners use: its entities go first
  trainer::PolicyPublisher deploy_;
};

// Transitions (obs k, action answering k by `version`, obs k+1 of the same episode)
// as data set CSV. Returns {rows, trajectories}.
// Per observation value, the [low, high] a transition must stay inside (both ends).
using ObservationBox = std::vector<std::pair<double, double>>;

std::pair<std::size_t, std::size_t> write_transitions(const plants::Plant& plant,
                                                      const std::map<std::uint64_t, ObsRecord>& obs,
                                                      const std::map<std::uint64_t, ActRecord>& acts,
                                                      const std::set<std::uint64_t>& versions, const std::string& path,
                                                      const ObservationBox* box = nullptr);

}  // namespace fuzzyrl::trainer
