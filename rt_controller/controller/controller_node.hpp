#pragma once
// ControllerNode: the controller process's threads around a ControllerCore.
//
//   DDS observation listener --LatestValue--> RT thread (PeriodicLoop + core.cycle)
//     (trigger = "observation": the listener also posts a WakeSignal the RT thread sleeps on)
//   RT thread --SpscRing<ActionSample>--> writer thread --> action topic
//   RT thread --SpscRing<CycleTiming>--> policy/status thread --> status topic
//   policy topic listener --queue--> policy/status thread --PolicySlot--> RT thread
//     (a message marked shadow goes to the shadow slot instead)
//   RT thread --SpscRing<ShadowRecord>--> policy/status thread (the shadow's figures)
//
// Thread contract: construct, start(), stop() and destroy from one (main) thread.
// The constructor creates the DDS participant via fuzzyrl::dds::make_participant()
// and throws std::runtime_error / ConfigError naming what failed. Only the RT thread
// is real-time; every other thread may allocate and lock.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "idl/dds_participant.hpp"
#include "rt_controller/controller/config.hpp"
#include "rt_controller/controller/controller_core.hpp"
#include "rt_controller/policy/histogram.hpp"
#include "rt_controller/controller/policy_intake.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::controller {

// Hooks for the benchmark (run in the thread named; must be quick).
struct NodeHooks {
  // Writer thread, after an action was written; `write_ns` is when write() was called.
  std::function<void(const ActionSample&, std::int64_t write_ns)> on_action_written;
  // Policy/status thread, for every cycle timing drained.
  std::function<void(const CycleTiming&)> on_timing;
  // Policy/status thread, for every shadow evaluation record drained.
  std::function<void(const ShadowRecord&)> on_shadow_record;
};

class ControllerNode {
 public:
  ControllerNode(const ControllerConfig& config, std::function<void(const std::string&)> log, NodeHooks hooks = {});
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  // Main thread, before start(): admits the initial policy; throws ConfigError with
  // the rejection reason.
  void set_initial_policy(const policy::Policy& policy);

  void start();
  // Stops the threads (bounded: each thread wakes within a period or a status period).
  void stop();

  const ControllerCore& core() const { return *core_; }
  const PeriodicLoop& loop() const { return *loop_; }
  std::uint64_t rejected_observations() const { return rejected_observations_.load(); }
  std::uint64_t rejections() const;
  std::string last_rejection_reason() const;
  const SettingsReport& rt_settings() const { return rt_report_; }

 private:
  struct Dds;
  friend struct Dds;
  void rt_main();
  void writer_main();
  void policy_main();
  void on_observation_sample(const void* sample);
  void enqueue_policy(policy::Policy p, bool shadow);
  void admit_and_offer(const policy::Policy& p, bool shadow);
  void drain_shadow_records();
  // Counts a rejection and reports it in the status (also for messages that cannot be
  // read as a policy at all).
  void record_rejection(std::uint64_t version, const std::string& reason);
  void publish_status();

  ControllerConfig config_;
  std::function<void(const std::string&)> log_;
  NodeHooks hooks_;
  const policy::PlantSpec* spec_;
  std::uint32_t plant_id_;
  std::unique_ptr<ControllerCore> core_;
  std::unique_ptr<PeriodicLoop> loop_;
  std::unique_ptr<PolicyIntake> intake_;
  std::unique_ptr<Dds> dds_;

  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::thread rt_thread_, writer_thread_, policy_thread_;
  SettingsReport rt_report_;
  std::atomic<bool> rt_ready_{false};
  bool observation_trigger_ = false;  // config trigger = "observation"
  WakeSignal observation_signal_;     // DDS reader thread -> RT thread (observation trigger)

  std::mutex observation_mutex_;  // DDS listener threads only, never the RT thread
  std::atomic<std::uint64_t> rejected_observations_{0};

  mutable std::mutex policy_mutex_;  // queue and rejection record, non-RT threads
  std::condition_variable policy_cv_;
  struct IncomingPolicy {
    policy::Policy policy;
    bool shadow = false;
  };
  std::deque<IncomingPolicy> policy_queue_;
  std::uint64_t rejections_ = 0;
  std::uint64_t last_rejected_version_ = 0;
  std::string last_rejection_reason_;

  policy::Histogram lateness_, exec_;  // policy/status thread

  // The shadow's figures, of version shadow_stats_version_ (policy/status thread).
  struct ShadowStats {
    std::uint64_t version = 0;
    std::uint64_t records = 0;
    std::uint64_t at_limit = 0;
    double diff_sum = 0.0;
    policy::Histogram diff_micro;  // |shadow - active| in millionths of an action unit
    policy::Histogram exec;
  };
  ShadowStats shadow_stats_;
};

}  // namespace fuzzyrl::controller
