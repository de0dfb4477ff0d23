#include "rt_controller/controller/controller_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <variant>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/dds_qos.hpp"
#include "idl/fuzzyrl.h"
#include "idl/fuzzyrlPubSubTypes.h"
#include "idl/tolerant_type.hpp"
#include "idl/topics.hpp"
#include "idl/policy_msg.hpp"

namespace fuzzyrl::controller {

namespace fdds = eprosima::fastdds::dds;

namespace {

dds::Transport transport_of(const std::string& name) {
  if (name == "shm") return dds::Transport::kShmOnly;
  if (name == "udp") return dds::Transport::kUdpOnly;
  return dds::Transport::kDefault;
}

// Calls `fn(reader)` on each data-available event.
class Listener : public fdds::DataReaderListener {
 public:
  explicit Listener(std::function<void(fdds::DataReader*)> fn) : fn_(std::move(fn)) {}
  void on_data_available(fdds::DataReader* reader) override { fn_(reader); }

 private:
  std::function<void(fdds::DataReader*)> fn_;
};

fdds::Topic* make_topic(fdds::DomainParticipant* p, const std::string& name, fdds::TypeSupport& type) {
  type.register_type(p);
  fdds::Topic* t = p->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("cannot create DDS topic '" + name + "'");
  return t;
}

template <typename T>
T* require(T* entity, const std::string& what) {
  if (entity == nullptr) throw std::runtime_error("cannot create DDS " + what);
  return entity;
}

double us(std::uint64_t ns) { return static_cast<double>(ns) / 1000.0; }

}  // namespace

// Listeners are declared before the participant so that they outlive its readers.
struct ControllerNode::Dds {
  Listener observation_listener;
  Listener policy_listener;
  // The two topics the controller reads: a malformed sample must not end the process.
  fdds::TypeSupport observation_type{new dds::Tolerant<msg::ObservationPubSubType, msg::Observation>()};
  fdds::TypeSupport action_type{new msg::ActionPubSubType()};
  fdds::TypeSupport policy_type;
  fdds::TypeSupport status_type{new msg::ControllerStatusPubSubType()};
  dds::ParticipantPtr participant;
  fdds::DataWriter* action_writer = nullptr;
  fdds::DataWriter* status_writer = nullptr;

  Dds(ControllerNode& node)
      : observation_listener([&node](fdds::DataReader* r) {
          msg::Observation sample;
          fdds::SampleInfo info;
          // A malformed sample never gets here: its Tolerant type makes Fast DDS drop it.
          while (r->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
            if (info.valid_data) node.on_observation_sample(&sample);
          }
        }),
        policy_listener([&node](fdds::DataReader* r) {
          fdds::SampleInfo info;
          while (true) {
            msg::Policy sample;  // fresh per sample: nothing carries over from the previous one
            if (r->take_next_sample(&sample, &info) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) break;
            if (!info.valid_data) continue;
            if (dds::last_sample_malformed()) continue;  // recorded by policy_type
            try {
              node.enqueue_policy(dds::from_msg(sample), sample.shadow());
            } catch (const std::exception& e) {
              node.record_rejection(sample.version(), e.what());
            }
          }
        }),
        policy_type(new dds::Tolerant<msg::PolicyPubSubType, msg::Policy>([&node](const std::string& why) {
          node.record_rejection(0, "malformed policy sample (not the CDR of a fuzzyrl policy message: " + why + ")");
        })) {
    const ControllerConfig& c = node.config_;
    dds::ParticipantOptions options;
    options.transport = transport_of(c.transport);
    options.security = c.dds_security;
    participant = dds::make_participant(c.domain, "fuzzyrl-controller", dds::Role::kController, options);
    fdds::DomainParticipant* p = participant.get();
    auto* obs_topic = make_topic(p, dds::observation_topic(c.plant), observation_type);
    auto* action_topic = make_topic(p, dds::action_topic(c.plant), action_type);
    auto* policy_topic = make_topic(p, dds::kPolicyTopic, policy_type);
    auto* status_topic = make_topic(p, dds::kControllerStatusTopic, status_type);
    auto* pub = require(p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
    auto* sub = require(p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
    // QoS by profile (config/dds/qos_profiles.xml), the same the other processes pick.
    const auto action_qos = dds::writer_qos(*pub, c.action_reliable ? dds::qos::kActionWriterReliable
                                                                     : dds::qos::kActionWriterBestEffort);
    action_writer = require(pub->create_datawriter(action_topic, action_qos), "action writer");
    status_writer = require(pub->create_datawriter(status_topic, dds::writer_qos(*pub, dds::qos::kStatusWriter)),
                            "status writer");
    require(sub->create_datareader(obs_topic, dds::reader_qos(*sub, dds::qos::kObservationReader), &observation_listener),
            "observation reader");
    require(sub->create_datareader(policy_topic, dds::reader_qos(*sub, dds::qos::kPolicyReader), &policy_listener),
            "policy reader");
  }
};

ControllerNode::ControllerNode(const ControllerConfig& config, std::function<void(const std::string&)> log,
                               NodeHooks hooks)
    : config_(config), log_(std::move(log)), hooks_(std::move(hooks)) {
  check_config(config_, "controller config");
  spec_ = policy::find_plant_spec(config_.plant);
  plant_id_ = dds::plant_id(config_.plant);
  CoreOptions o;
  o.spec = spec_;
  o.observation_values = spec_->inputs.size() / static_cast<std::size_t>(spec_->history);
  o.history = static_cast<std::size_t>(config_.history);
  o.period_ns = static_cast<std::int64_t>(1e9 / config_.rate_hz);
  o.watchdog_periods = config_.watchdog_periods;
  o.safe_action = config_.safe_action;
  o.publish_every_cycle = config_.publish_every_cycle;
  o.bumpless_max_step = config_.bumpless_max_step;
  o.bumpless_actions = config_.bumpless_actions;
  o.clock_ns = &monotonic_ns;
  observation_trigger_ = config_.trigger == Trigger::kObservation;
  core_ = std::make_unique<ControllerCore>(o);
  loop_ = std::make_unique<PeriodicLoop>(o.period_ns);
  intake_ = std::make_unique<PolicyIntake>(*spec_, core_->window_depth());
  dds_ = std::make_unique<Dds>(*this);
}

ControllerNode::~ControllerNode() {
  stop();
  dds_.reset();  // no listener runs after this
}

void ControllerNode::set_initial_policy(const policy::Policy& p) {
  auto result = intake_->admit(p, monotonic_ns());
  if (auto* r = std::get_if<Rejection>(&result)) {
    throw ConfigError("initial policy version " + std::to_string(r->version) + " rejected: " + r->reason);
  }
  core_->slot().offer(std::move(std::get<std::unique_ptr<ActivePolicy>>(result)));
}

void ControllerNode::start() {
  if (started_.exchange(true)) return;
  policy_thread_ = std::thread([this] { policy_main(); });
  writer_thread_ = std::thread([this] { writer_main(); });
  rt_thread_ = std::thread([this] { rt_main(); });
  // Report the RT settings once the RT thread has applied them (bounded wait).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!rt_ready_.load() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (const auto& line : rt_report_.lines) log_("rt thread: " + line);
}

void ControllerNode::stop() {
  if (!started_.load() || stop_.exchange(true)) return;
  if (observation_trigger_) observation_signal_.post(monotonic_ns());  // do not wait for the timeout
  core_->wake_writer();
  policy_cv_.notify_all();
  if (rt_thread_.joinable()) rt_thread_.join();
  core_->wake_writer();
  if (writer_thread_.joinable()) writer_thread_.join();
  if (policy_thread_.joinable()) policy_thread_.join();
}

void ControllerNode::rt_main() {
  ThreadSettings s;
  s.lock_memory = config_.lock_memory;
  s.fifo_priority = config_.priority;
  s.cpu = config_.cpu;
  rt_report_ = apply_thread_settings(s);
  // Fault the stack in now so the loop does not page-fault on first use.
  volatile char stack[64 * 1024];
  for (std::size_t i = 0; i < sizeof(stack); i += 4096) stack[i] = 0;
  rt_report_.lines.push_back(observation_trigger_
                                 ? "trigger: observation (wakes on arrival via futex; watchdog timeout one period)"
                                 : "trigger: time (one cycle per period deadline)");
  rt_ready_.store(true);
  if (observation_trigger_) {
    loop_->run_triggered(stop_, observation_signal_, [this](std::int64_t, std::int64_t wake) { core_->cycle(wake); });
  } else {
    loop_->run(stop_, [this](std::int64_t, std::int64_t wake) { core_->cycle(wake); });
  }
}

void ControllerNode::writer_main() {
  if (config_.io_cpu >= 0) {
    ThreadSettings s;
    s.lock_memory = false;
    s.cpu = config_.io_cpu;
    s.fine_timer_slack = false;
    for (const auto& line : apply_thread_settings(s).lines) log_("writer thread: " + line);
  }
  msg::Action m;
  m.plant(plant_id_);
  ActionSample a;
  std::uint32_t seen = core_->action_signal();
  while (true) {
    while (core_->pop_action(a)) {
      m.obs_seq(a.obs_seq);
      m.obs_stamp_ns(a.obs_stamp_ns);
      m.stamp_ns(a.stamp_ns);
      m.n_values(a.n_values);
      for (std::size_t i = 0; i < kMaxActionValues; ++i) m.values()[i] = a.values[i];
      m.policy_version(a.policy_version);
      m.hold(a.hold);
      const std::int64_t write_ns = monotonic_ns();
      dds_->action_writer->write(&m);
      if (hooks_.on_action_written) hooks_.on_action_written(a, write_ns);
    }
    if (stop_.load()) break;
    seen = core_->wait_action(seen);
  }
}

void ControllerNode::on_observation_sample(const void* raw) {
  const auto& m = *static_cast<const msg::Observation*>(raw);
  const std::size_t expected = spec_->inputs.size() / static_cast<std::size_t>(spec_->history);
  if (m.plant() != plant_id_ || m.n_values() != expected) {
    const auto n = rejected_observations_.fetch_add(1) + 1;
    // Say it the first time and then rarely, so a flood does not flood the log.
    if (n == 1 || n % 1000 == 0) {
      log_("observation rejected (" + std::to_string(n) + " so far): plant " + std::to_string(m.plant()) +
           " n_values " + std::to_string(m.n_values()) + ", expected plant " + std::to_string(plant_id_) +
           " with " + std::to_string(expected) + " values");
    }
    return;
  }
  ObservationSample s;
  s.seq = m.seq();
  s.episode = m.episode();
  s.stamp_ns = m.stamp_ns();
  s.n_values = m.n_values();
  s.valid = true;
  for (std::size_t i = 0; i < kMaxObservationValues; ++i) s.values[i] = m.values()[i];
  // The buffer has one writer; Fast DDS may call listeners from more than one thread.
  std::lock_guard<std::mutex> lock(observation_mutex_);
  s.received_ns = monotonic_ns();
  core_->write_observation(s);
  if (observation_trigger_) observation_signal_.post(s.received_ns);
}

void ControllerNode::enqueue_policy(policy::Policy p, bool shadow) {
  {
    std::lock_guard<std::mutex> lock(policy_mutex_);
    policy_queue_.push_back({std::move(p), shadow});
  }
  policy_cv_.notify_one();
}

void ControllerNode::admit_and_offer(const policy::Policy& p, bool shadow) {
  auto result = intake_->admit(p, monotonic_ns(), shadow ? PolicyIntake::Slot::kShadow : PolicyIntake::Slot::kActive);
  if (auto* r = std::get_if<Rejection>(&result)) {
    record_rejection(r->version, shadow ? "shadow: " + r->reason : r->reason);
    return;
  }
  if (shadow) log_("policy version " + std::to_string(p.version) + " installed in the shadow slot (it never acts)");
  // A policy offered but not yet taken up is replaced and freed here, off the RT thread.
  auto& slot = shadow ? core_->shadow_slot() : core_->slot();
  slot.offer(std::move(std::get<std::unique_ptr<ActivePolicy>>(result)));
}

void ControllerNode::drain_shadow_records() {
  ShadowRecord r;
  while (core_->pop_shadow_record(r)) {
    if (r.version != shadow_stats_.version) {
      shadow_stats_ = ShadowStats{};
      shadow_stats_.version = r.version;
    }
    ++shadow_stats_.records;
    if (r.at_limit) ++shadow_stats_.at_limit;
    shadow_stats_.diff_sum += r.diff;
    shadow_stats_.diff_micro.add(static_cast<std::int64_t>(std::llround(std::min(r.diff, 1e12) * 1e6)));
    shadow_stats_.exec.add(r.exec_ns);
    if (hooks_.on_shadow_record) hooks_.on_shadow_record(r);
  }
}

void ControllerNode::record_rejection(std::uint64_t version, const std::string& reason) {
  log_("policy version " + std::to_string(version) + " rejected: " + reason);
  std::lock_guard<std::mutex> lock(policy_mutex_);
  ++rejections_;
  last_rejected_version_ = version;
  last_rejection_reason_ = reason;
}

std::uint64_t ControllerNode::rejections() const {
  std::lock_guard<std::mutex> lock(policy_mutex_);
  return rejections_;
}

std::string ControllerNode::last_rejection_reason() const {
  std::lock_guard<std::mutex> lock(policy_mutex_);
  return last_rejection_reason_;
}

void ControllerNode::policy_main() {
  using clock = std::chrono::steady_clock;
  const auto status_period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config_.status_rate_hz));
  auto next_status = clock::now() + status_period;
  std::vector<IncomingPolicy> batch;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(policy_mutex_);
      policy_cv_.wait_until(lock, next_status, [this] { return stop_.load() || !policy_queue_.empty(); });
      batch.assign(std::make_move_iterator(policy_queue_.begin()), std::make_move_iterator(policy_queue_.end()));
      policy_queue_.clear();
    }
    for (const auto& in : batch) admit_and_offer(in.policy, in.shadow);
    batch.clear();
    core_->slot().collect();
    core_->shadow_slot().collect();
    drain_shadow_records();
    CycleTiming t;
    while (loop_->pop_timing(t)) {
      lateness_.add(t.wake_ns - t.deadline_ns);
      exec_.add(t.end_ns - t.wake_ns);
      if (hooks_.on_timing) hooks_.on_timing(t);
    }
    if (clock::now() >= next_status) {
      publish_status();
      next_status += status_period;
      if (next_status < clock::now()) next_status = clock::now() + status_period;
    }
    if (stop_.load()) break;
  }
  core_->slot().collect();
  core_->shadow_slot().collect();
}

void ControllerNode::publish_status() {
  const CoreCounters& k = core_->counters();
  msg::ControllerStatus s;
  s.plant(config_.plant);
  s.state(static_cast<msg::ControllerState>(k.state.load(std::memory_order_relaxed)));
  s.active_version(k.active_version.load(std::memory_order_relaxed));
  s.cycles(k.cycles.load(std::memory_order_relaxed));
  s.deadline_misses(loop_->misses());
  s.hold_entries(k.hold_entries.load(std::memory_order_relaxed));
  s.stale_cycles(k.stale_cycles.load(std::memory_order_relaxed));
  s.lateness_p50_us(us(lateness_.quantile(0.5)));
  s.lateness_p99_us(us(lateness_.quantile(0.99)));
  s.lateness_max_us(us(lateness_.max()));
  s.exec_p50_us(us(exec_.quantile(0.5)));
  s.exec_p99_us(us(exec_.quantile(0.99)));
  s.exec_max_us(us(exec_.max()));
  s.last_swap_version(k.last_swap_version.load(std::memory_order_relaxed));
  s.last_swap_stamp_ns(k.last_swap_ns.load(std::memory_order_relaxed));
  s.rejected_observations(rejected_observations_.load());
  s.invalid_observations(k.invalid_observations.load(std::memory_order_relaxed));
  s.invalid_actions(k.invalid_actions.load(std::memory_order_relaxed));
  s.actions_dropped(k.actions_dropped.load(std::memory_order_relaxed));
  const std::uint64_t shadow = k.shadow_version.load(std::memory_order_relaxed);
  s.shadow_version(shadow);
  s.shadow_promotions(k.shadow_promotions.load(std::memory_order_relaxed));
  if (shadow != 0) {
    s.shadow_since_ns(k.shadow_since_ns.load(std::memory_order_relaxed));
    s.shadow_cycles(k.shadow_cycles.load(std::memory_order_relaxed));
    s.shadow_nonfinite(k.shadow_nonfinite.load(std::memory_order_relaxed));
    const ShadowStats& st = shadow_stats_;
    if (st.version == shadow && st.records > 0) {
      s.shadow_diff_mean(st.diff_sum / static_cast<double>(st.records));
      s.shadow_diff_p99(static_cast<double>(st.diff_micro.quantile(0.99)) * 1e-6);
      s.shadow_diff_max(static_cast<double>(st.diff_micro.max()) * 1e-6);
      s.shadow_limit_share(static_cast<double>(st.at_limit) / static_cast<double>(st.records));
      s.shadow_exec_p99_us(us(st.exec.quantile(0.99)));
      s.shadow_exec_max_us(us(st.exec.max()));
    }
  }
  {
    std::lock_guard<std::mutex> lock(policy_mutex_);
    s.last_rejected_version(last_rejected_version_);
    // The IDL bounds the reason to 256 characters.
    s.last_rejection_reason(last_rejection_reason_.substr(0, 255));
    s.rejections(rejections_);
  }
  dds_->status_writer->write(&s);
}

}  // namespace fuzzyrl::controller
