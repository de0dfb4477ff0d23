// `fuzzyrl bench controller --rate HZ --seconds S [--repeats N] [--trigger T] [--json]`: the real-time controller
// measured side by side with the machine's own limits (issue 7).
//
// Everything runs in this one process: the controller (ControllerNode: RT thread,
// writer thread, policy/status thread, its own DDS participant) and, on separate DDS
// participants, a plant that publishes observations and reads actions, a trainer that
// publishes policies, and a raw ping-pong pair. Fast DDS intraprocess delivery is
// switched off, so samples really cross the chosen transport (SHM or UDP loopback).
// For each transport and each tuning (normal scheduling / SCHED_FIFO + pinning):
//   (a) bare absolute-deadline sleep loop, same thread settings, S seconds;
//   (b) controller wake-up lateness and execution time, S seconds, plant at the same rate;
//   (c) end-to-end observation publication -> action arrival at the plant, with its parts;
//   (d) raw ping-pong (Observation out, Action back) on the same transport and QoS;
//   (e) hot-swap latency (policy published -> first action computed by it), 1,000 swaps;
//   (f) S seconds more with a shadow policy of the same size as the active one: the
//       controller's lateness and execution time with the shadow beside (b)'s without,
//       and the shadow evaluation's own execution time.
// (b), (c) and (e) run once per controller trigger ("time": a cycle per period;
// "observation": a cycle per observation arrival). The phases are repeated
// (--repeats N) and interleaved: repeat 1 of every variant, then repeat 2, ..., and
// each target is judged on the median over repeats of the ratio measured within the
// same repeat, because on a shared virtual machine single phases swing by 20x.
// --security both runs every variant with DDS Security on and off, side by side, and
// reports what security costs (end-to-end p99, swap latency p99) as same-repeat ratios.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <nlohmann/json.hpp>

#include "idl/dds_qos.hpp"
#include "idl/dds_participant.hpp"
#include "idl/fuzzyrl.h"
#include "idl/fuzzyrlPubSubTypes.h"
#include "idl/topics.hpp"
#include "rt_controller/controller/controller_node.hpp"
#include "idl/policy_msg.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace ctl = fuzzyrl::controller;
using eprosima::fastrtps::types::ReturnCode_t;
using nlohmann::json;

constexpr int kSwaps = 1000;
constexpr int kRtPriority = 80;
constexpr int kRtCpu = 1;

struct Options {
  double rate_hz = 1000.0;
  double seconds = 5.0;
  std::string transport = "both";  // shm, udp, both
  std::string tuning = "both";     // normal, rt, both
  int domain = 90;
  double plant_lead_us = 250.0;  // < 0: free-running plant phase
  int repeats = 5;
  std::string trigger = "both";  // time, observation, both
  std::string security = "on";   // on, off, both (default: off when FUZZYRL_DDS_SECURITY=off)
  bool json = false;
};

// "1.23 1.10 0.98" (1, 5, 15 min), recorded beside each phase: the machine is shared.
std::string load_average() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f == nullptr) return "?";
  double a = 0, b = 0, c = 0;
  const int n = std::fscanf(f, "%lf %lf %lf", &a, &b, &c);
  std::fclose(f);
  if (n != 3) return "?";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.2f %.2f %.2f", a, b, c);
  return buf;
}

void progress(const std::string& line) { std::fprintf(stderr, "bench controller: %s\n", line.c_str()); }

// p50/p99/p99.9/max in microseconds of nanosecond samples.
dds::ParticipantOptions participant_options(const std::string& transport, bool secure) {
  dds::ParticipantOptions options;
  options.transport = transport == "shm" ? dds::Transport::kShmOnly : dds::Transport::kUdpOnly;
  options.security = secure;
  return options;
}

json percentiles(std::vector<std::int64_t> v) {
  if (v.empty()) return json{{"n", 0}};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    return static_cast<double>(v[std::min(idx, v.size() - 1)]) / 1000.0;
  };
  return json{{"n", v.size()}, {"p50", at(0.5)}, {"p99", at(0.99)}, {"p999", at(0.999)},
              {"max", static_cast<double>(v.back()) / 1000.0}};
}


ctl::ThreadSettings settings_for(bool rt) {
  ctl::ThreadSettings s;
  s.lock_memory = true;
  s.fifo_priority = rt ? kRtPriority : 0;
  s.cpu = rt ? kRtCpu : -1;
  return s;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

// (a) The bare loop: nothing but absolute-deadline sleeps on a thread tuned like the RT thread.
json bare_loop(const Options& o, bool rt, std::vector<std::string>& settings_lines) {
  const auto period = static_cast<std::int64_t>(1e9 / o.rate_hz);
  const auto cycles = static_cast<std::uint64_t>(o.rate_hz * o.seconds);
  ctl::PeriodicLoop loop(period);
  std::vector<std::int64_t> lateness;
  lateness.reserve(cycles);
  std::atomic<bool> stop{false};
  std::thread t([&] {
    settings_lines = ctl::apply_thread_settings(settings_for(rt)).lines;
    ctl::CycleTiming timing;
    loop.run(stop, [&](std::int64_t, std::int64_t) {
      // Drain our own timing ring in the cycle: the bare loop has no other thread.
      while (loop.pop_timing(timing)) lateness.push_back(timing.wake_ns - timing.deadline_ns);
    }, cycles);
    while (loop.pop_timing(timing)) lateness.push_back(timing.wake_ns - timing.deadline_ns);
  });
  t.join();
  const double misses_per_s = static_cast<double>(loop.misses()) / o.seconds;
  return json{{"lateness_us", percentiles(lateness)}, {"misses", loop.misses()}, {"cycles", loop.cycles()},
              {"misses_per_s", misses_per_s}};
}

// Calls `fn(reader)` on each data-available event.
class Listener : public fdds::DataReaderListener {
 public:
  explicit Listener(std::function<void(fdds::DataReader*)> fn) : fn_(std::move(fn)) {}
  void on_data_available(fdds::DataReader* r) override { fn_(r); }

 private:
  std::function<void(fdds::DataReader*)> fn_;
};

bool wait_matched(const std::function<bool()>& ok, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

std::size_t writer_matches(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return static_cast<std::size_t>(s.current_count);
}
std::size_t reader_matches(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return static_cast<std::size_t>(s.current_count);
}

// Per-observation records of the controller run, indexed by observation seq.
struct E2eRecords {
  std::vector<std::int64_t> published, received, wake, written, arrived;
  explicit E2eRecords(std::size_t n) : published(n, 0), received(n, 0), wake(n, 0), written(n, 0), arrived(n, 0) {}
};

// (b), (c), (e): the controller with a plant and a trainer on their own participants.
json controller_run(const Options& o, bool rt, const std::string& transport, bool secure, int domain,
                    const std::string& trigger) {
  const auto period = static_cast<std::int64_t>(1e9 / o.rate_hz);
  const auto n_obs = static_cast<std::size_t>(o.rate_hz * o.seconds);
  const std::size_t capacity = 2 * n_obs + kSwaps * 8 + 1000;
  E2eRecords rec(capacity);
  std::vector<std::int64_t> swap_published(kSwaps + 2, 0), swap_first_action(kSwaps + 2, 0);
  // Timing records with their deadlines, collected by the node's policy thread.
  std::vector<ctl::CycleTiming> timings;
  timings.reserve(static_cast<std::size_t>(o.rate_hz * (2 * o.seconds + 15 + kSwaps * 0.004)));
  std::vector<std::int64_t> shadow_exec;
  shadow_exec.reserve(capacity);

  ctl::ControllerConfig c;
  c.plant = "cartpole";
  c.rate_hz = o.rate_hz;
  c.watchdog_periods = 1000;
  c.domain = domain;
  c.priority = rt ? kRtPriority : 0;
  c.cpu = rt ? kRtCpu : -1;
  c.io_cpu = rt ? kRtCpu : -1;
  c.transport = transport;
  c.trigger = ctl::parse_trigger(trigger, "--trigger");
  c.action_reliable = false;  // real-time QoS: best effort both ways, as the ping-pong
  c.dds_security = secure;
  ctl::NodeHooks hooks;
  hooks.on_action_written = [&](const ctl::ActionSample& a, std::int64_t written) {
    if (a.obs_seq < capacity) {
      rec.received[a.obs_seq] = a.obs_received_ns;
      rec.wake[a.obs_seq] = a.cycle_wake_ns;
      rec.written[a.obs_seq] = written;
    }
  };
  hooks.on_timing = [&](const ctl::CycleTiming& t) {
    if (timings.size() < timings.capacity()) timings.push_back(t);
  };
  hooks.on_shadow_record = [&](const ctl::ShadowRecord& r) {
    if (shadow_exec.size() < shadow_exec.capacity()) shadow_exec.push_back(r.exec_ns);
  };
  std::vector<std::string> log_lines;
  auto node = std::make_unique<ctl::ControllerNode>(c, [&](const std::string& l) { log_lines.push_back(l); }, hooks);
  node->set_initial_policy(policy::random_policy(policy::cartpole_spec(), 1));

  // The plant and the trainer.
  auto peer = dds::make_participant(domain, "bench-plant", dds::Role::kBench, participant_options(transport, secure));
  fdds::TypeSupport obs_type(new msg::ObservationPubSubType());
  fdds::TypeSupport action_type(new msg::ActionPubSubType());
  fdds::TypeSupport policy_type(new msg::PolicyPubSubType());
  obs_type.register_type(peer.get());
  action_type.register_type(peer.get());
  policy_type.register_type(peer.get());
  auto* pub = peer->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* sub = peer->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto* obs_writer = pub->create_datawriter(
      peer->create_topic(dds::observation_topic("cartpole"), obs_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
      dds::writer_qos(*pub, dds::qos::kObservationWriterRealtime));
  auto* policy_writer = pub->create_datawriter(
      peer->create_topic(dds::kPolicyTopic, policy_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
      dds::writer_qos(*pub, dds::qos::kPolicyWriter));
  Listener action_listener([&](fdds::DataReader* r) {
    msg::Action a;
    fdds::SampleInfo info;
    while (r->take_next_sample(&a, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now = ctl::monotonic_ns();
      if (!info.valid_data) continue;
      if (a.obs_seq() < capacity && rec.arrived[a.obs_seq()] == 0) rec.arrived[a.obs_seq()] = now;
      const auto v = a.policy_version();
      if (v >= 2 && v < swap_first_action.size() && swap_first_action[v] == 0) swap_first_action[v] = a.stamp_ns();
    }
  });
  auto* action_reader = sub->create_datareader(
      peer->create_topic(dds::action_topic("cartpole"), action_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
      dds::reader_qos(*sub, dds::qos::kActionReader), &action_listener);

  node->start();
  if (!wait_matched([&] { return writer_matches(obs_writer) > 0 && reader_matches(action_reader) > 0 &&
                                 writer_matches(policy_writer) > 0; }, 15.0)) {
    throw std::runtime_error("bench controller: DDS discovery between plant and controller timed out (15 s)");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  // The plant publishes one observation per period. With a lead L >= 0 it publishes L
  // before each controller deadline (the controller's deadlines are whole multiples
  // of the period), as a sensor sampled in sync with the control cycle; with L < 0
  // its phase is arbitrary and the wait for the next cycle is anywhere in [0, period).
  std::atomic<std::uint64_t> seq{0};
  std::atomic<bool> plant_stop{false};
  std::thread plant([&] {
    msg::Observation m;
    m.plant(msg::kPlantCartpole);
    m.n_values(4);
    std::int64_t next = ctl::monotonic_ns() + period;
    if (o.plant_lead_us >= 0) {
      next = ctl::PeriodicLoop::first_deadline(next, period) - static_cast<std::int64_t>(o.plant_lead_us * 1000.0);
    }
    while (!plant_stop.load()) {
      sleep_until_ns(next);
      next += period;
      const std::uint64_t s = seq.load() + 1;
      if (s >= capacity) break;
      const double t = static_cast<double>(s);
      m.seq(s);
      m.values()[0] = 0.3 * std::sin(0.01 * t);
      m.values()[1] = 0.2 * std::cos(0.01 * t);
      m.values()[2] = 0.1 * std::sin(0.003 * t);
      m.values()[3] = 0.1 * std::cos(0.003 * t);
      const std::int64_t stamp = ctl::monotonic_ns();
      m.stamp_ns(stamp);
      rec.published[s] = stamp;
      obs_writer->write(&m);
      seq.store(s);
    }
  });

  // (b) + (c): S seconds of plain control.
  const std::int64_t control_begin = ctl::monotonic_ns();
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const std::int64_t control_end = ctl::monotonic_ns();
  const std::uint64_t control_last_seq = seq.load();

  // (e): 1,000 swaps, spaced so that each is taken up before the next arrives (the
  // policy topic keeps only the last sample).
  const std::int64_t swap_spacing = std::max<std::int64_t>(4 * period, 3'000'000);
  const std::int64_t swap_begin = ctl::monotonic_ns();
  std::int64_t next_swap = swap_begin;
  for (int v = 2; v < kSwaps + 2; ++v) {
    policy::RandomPolicyOptions ro;
    ro.version = static_cast<std::uint64_t>(v);
    auto m = dds::to_msg(policy::random_policy(policy::cartpole_spec(), static_cast<std::uint64_t>(v), ro));
    sleep_until_ns(next_swap);
    next_swap += swap_spacing;
    swap_published[static_cast<std::size_t>(v)] = ctl::monotonic_ns();
    policy_writer->write(&m);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::int64_t swap_end = ctl::monotonic_ns();

  // (f): a shadow candidate of the active policy's size (the last swap's), newer than
  // every swap, then S seconds of control with it evaluated beside the active one.
  const std::uint64_t shadow_version = kSwaps + 2;
  {
    policy::RandomPolicyOptions ro;
    ro.version = shadow_version;
    auto m = dds::to_msg(policy::random_policy(policy::cartpole_spec(), 7'777, ro));
    m.shadow(true);
    policy_writer->write(&m);
  }
  const auto& counters = node->core().counters();
  if (!wait_matched([&] { return counters.shadow_version.load() == shadow_version; }, 5.0)) {
    throw std::runtime_error("bench controller: the shadow policy was not taken up within 5 s");
  }
  const std::int64_t shadow_begin = ctl::monotonic_ns();
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const std::int64_t shadow_end = ctl::monotonic_ns();
  const std::uint64_t shadow_evaluations = counters.shadow_cycles.load();
  plant_stop = true;
  plant.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  node->stop();
  const auto misses_total = node->loop().misses();
  const auto triggered_cycles = node->loop().triggered_cycles();
  const auto cycles_total = node->loop().cycles();
  peer.reset();  // no listener runs after this
  node.reset();

  // (b): timing of the control phase and misses of the swap phase.
  std::vector<std::int64_t> lateness, exec, shadow_lateness, shadow_cycle_exec;
  std::uint64_t control_misses = 0, swap_misses = 0, control_cycles = 0, shadow_misses = 0, shadow_cycles = 0;
  for (const auto& t : timings) {
    if (t.deadline_ns >= control_begin && t.deadline_ns < control_end) {
      lateness.push_back(t.wake_ns - t.deadline_ns);
      exec.push_back(t.end_ns - t.wake_ns);
      control_misses += t.missed;
      ++control_cycles;
    } else if (t.deadline_ns >= swap_begin && t.deadline_ns < swap_end) {
      swap_misses += t.missed;
    } else if (t.deadline_ns >= shadow_begin && t.deadline_ns < shadow_end) {
      shadow_lateness.push_back(t.wake_ns - t.deadline_ns);
      shadow_cycle_exec.push_back(t.end_ns - t.wake_ns);
      shadow_misses += t.missed;
      ++shadow_cycles;
    }
  }
  // (c): per observation of the control phase that got its action back.
  std::vector<std::int64_t> total, obs_transit, cycle_wait, compute_handoff, action_transit, without_wait;
  std::uint64_t lost = 0;
  for (std::size_t s = 1; s <= control_last_seq && s < capacity; ++s) {
    if (rec.published[s] < control_begin) continue;
    if (rec.arrived[s] == 0 || rec.written[s] == 0) {
      ++lost;
      continue;
    }
    total.push_back(rec.arrived[s] - rec.published[s]);
    obs_transit.push_back(rec.received[s] - rec.published[s]);
    cycle_wait.push_back(rec.wake[s] - rec.received[s]);
    compute_handoff.push_back(rec.written[s] - rec.wake[s]);
    action_transit.push_back(rec.arrived[s] - rec.written[s]);
    without_wait.push_back(total.back() - cycle_wait.back());
  }
  // (e)
  std::vector<std::int64_t> swap_latency;
  for (std::size_t v = 2; v < swap_first_action.size(); ++v) {
    if (swap_first_action[v] != 0 && swap_published[v] != 0) swap_latency.push_back(swap_first_action[v] - swap_published[v]);
  }
  const double swap_seconds = static_cast<double>(swap_end - swap_begin) / 1e9;
  return json{
      {"trigger", trigger},
      {"cycles_whole_run", cycles_total},
      {"cycles_woken_by_observation", triggered_cycles},
      {"controller", {{"lateness_us", percentiles(lateness)}, {"exec_us", percentiles(exec)},
                      {"misses", control_misses}, {"cycles", control_cycles},
                      {"misses_per_s", static_cast<double>(control_misses) / o.seconds},
                      {"misses_whole_run", misses_total}}},
      {"end_to_end_us", percentiles(total)},
      {"end_to_end_without_cycle_wait_us", percentiles(without_wait)},
      {"end_to_end_parts_us", {{"observation_transit", percentiles(obs_transit)},
                               {"wait_for_cycle", percentiles(cycle_wait)},
                               {"compute_and_handoff", percentiles(compute_handoff)},
                               {"action_transit", percentiles(action_transit)}}},
      {"end_to_end_unanswered", lost},
      {"swap", {{"swaps_published", kSwaps}, {"swaps_measured", swap_latency.size()},
                {"latency_us", percentiles(swap_latency)}, {"seconds", swap_seconds},
                {"controller_misses", swap_misses},
                {"controller_misses_per_s", static_cast<double>(swap_misses) / swap_seconds}}},
      {"shadow", {{"version", shadow_version}, {"evaluations", shadow_evaluations},
                  {"lateness_us", percentiles(shadow_lateness)}, {"exec_us", percentiles(shadow_cycle_exec)},
                  {"shadow_exec_us", percentiles(shadow_exec)}, {"misses", shadow_misses},
                  {"cycles", shadow_cycles}, {"misses_per_s", static_cast<double>(shadow_misses) / o.seconds}}},
      {"log", log_lines}};
}

// (d): raw ping-pong, Observation out and Action back, two participants, same transport and QoS.
json ping_pong(const Options& o, const std::string& transport, bool secure, int domain) {
  const auto n = static_cast<std::size_t>(std::min(o.rate_hz * o.seconds, 20000.0));
  const auto period = static_cast<std::int64_t>(1e9 / o.rate_hz);
  std::vector<std::int64_t> rtt(n + 1, 0);
  auto a = dds::make_participant(domain, "bench-ping", dds::Role::kBench, participant_options(transport, secure));
  auto b = dds::make_participant(domain, "bench-pong", dds::Role::kBench, participant_options(transport, secure));
  fdds::TypeSupport oa(new msg::ObservationPubSubType()), aa(new msg::ActionPubSubType());
  fdds::TypeSupport ob(new msg::ObservationPubSubType()), ab(new msg::ActionPubSubType());
  oa.register_type(a.get());
  aa.register_type(a.get());
  ob.register_type(b.get());
  ab.register_type(b.get());
  auto* ping_topic_a = a->create_topic("fuzzyrl/bench/ping", oa.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pong_topic_a = a->create_topic("fuzzyrl/bench/pong", aa.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* ping_topic_b = b->create_topic("fuzzyrl/bench/ping", ob.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pong_topic_b = b->create_topic("fuzzyrl/bench/pong", ab.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  // The plant's real-time observation writer and action reader QoS on both legs.
  auto* pub_a = a->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* pub_b = b->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* sub_a = a->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto* sub_b = b->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto* ping_writer = pub_a->create_datawriter(ping_topic_a, dds::writer_qos(*pub_a, dds::qos::kObservationWriterRealtime));
  auto* pong_writer = pub_b->create_datawriter(pong_topic_b, dds::writer_qos(*pub_b, dds::qos::kObservationWriterRealtime));
  Listener ponger([&](fdds::DataReader* r) {
    msg::Observation m;
    fdds::SampleInfo info;
    msg::Action reply;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      reply.obs_seq(m.seq());
      reply.obs_stamp_ns(m.stamp_ns());
      reply.n_values(1);
      pong_writer->write(&reply);
    }
  });
  Listener pinger([&](fdds::DataReader* r) {
    msg::Action m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now = ctl::monotonic_ns();
      if (info.valid_data && m.obs_seq() <= n && rtt[m.obs_seq()] == 0) rtt[m.obs_seq()] = now - m.obs_stamp_ns();
    }
  });
  auto* ping_reader = sub_b->create_datareader(ping_topic_b, dds::reader_qos(*sub_b, dds::qos::kActionReader), &ponger);
  auto* pong_reader = sub_a->create_datareader(pong_topic_a, dds::reader_qos(*sub_a, dds::qos::kActionReader), &pinger);
  if (!wait_matched([&] { return writer_matches(ping_writer) > 0 && writer_matches(pong_writer) > 0 &&
                                 reader_matches(ping_reader) > 0 && reader_matches(pong_reader) > 0; }, 15.0)) {
    throw std::runtime_error("bench controller: ping-pong discovery timed out (15 s)");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  msg::Observation m;
  m.plant(msg::kPlantCartpole);
  m.n_values(4);
  std::int64_t next = ctl::monotonic_ns();
  for (std::size_t s = 1; s <= n; ++s) {
    sleep_until_ns(next);
    next += period;
    m.seq(s);
    m.stamp_ns(ctl::monotonic_ns());
    ping_writer->write(&m);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  a.reset();
  b.reset();
  std::vector<std::int64_t> got;
  for (std::size_t s = 1; s <= n; ++s) {
    if (rtt[s] > 0) got.push_back(rtt[s]);
  }
  return json{{"round_trip_us", percentiles(got)}, {"sent", n}, {"lost", n - got.size()}};
}

double ratio(const json& a, const json& b, const char* key) {
  if (!a.contains(key) || !b.contains(key)) return 0.0;
  const double den = b[key].get<double>();
  return den > 0 ? a[key].get<double>() / den : 0.0;
}

// Same-repeat ratios and the thresholds for one controller run against the
// bare loop and ping-pong of the same repeat.
json targets_of(const Options& o, const json& ctrl, const json& bare, const json& pp) {
  const double lat_ratio = ratio(ctrl["controller"]["lateness_us"], bare["lateness_us"], "p99");
  const double e2e_ratio = ratio(ctrl["end_to_end_us"], pp["round_trip_us"], "p99");
  const double e2e_nowait_ratio = ratio(ctrl["end_to_end_without_cycle_wait_us"], pp["round_trip_us"], "p99");
  const double swap_p99 = ctrl["swap"]["latency_us"].value("p99", 0.0);
  const double swap_misses_per_s = ctrl["swap"]["controller_misses_per_s"].get<double>();
  const double bare_misses_per_s = bare["misses_per_s"].get<double>();
  // A bare loop without misses is floored at one miss over its phase, so that the
  // ratio stays defined (and a controller with no misses either gets 0).
  const double swap_misses_ratio = swap_misses_per_s / std::max(bare_misses_per_s, 1.0 / o.seconds);
  const double shadow_lat_ratio = ratio(ctrl["shadow"]["lateness_us"], bare["lateness_us"], "p99");
  const double shadow_exec_ratio = ratio(ctrl["shadow"]["exec_us"], ctrl["controller"]["exec_us"], "p99");
  return json{
      {"shadow_lateness_p99_ratio_to_bare", shadow_lat_ratio},
      {"shadow_lateness_p99_within_1_5x", shadow_lat_ratio > 0 && shadow_lat_ratio <= 1.5},
      {"shadow_exec_p99_ratio_to_without", shadow_exec_ratio},
      {"lateness_p99_ratio_to_bare", lat_ratio}, {"lateness_p99_within_1_5x", lat_ratio > 0 && lat_ratio <= 1.5},
      {"swap_misses_per_s", swap_misses_per_s}, {"bare_misses_per_s", bare_misses_per_s},
      {"swap_misses_ratio_to_bare", swap_misses_ratio},
      {"swaps_add_no_misses", swap_misses_per_s <= bare_misses_per_s},
      {"e2e_p99_ratio_to_ping_pong", e2e_ratio}, {"e2e_p99_within_2x", e2e_ratio > 0 && e2e_ratio <= 2.0},
      {"e2e_without_cycle_wait_p99_ratio_to_ping_pong", e2e_nowait_ratio},
      {"swap_latency_p99_us", swap_p99}, {"swap_latency_p99_under_5ms", swap_p99 > 0 && swap_p99 < 5000.0}};
}

// One repeat of one variant: (a), then (b, c, e) for each trigger, then (d).
json run_repeat(const Options& o, const std::string& transport, bool rt, bool secure, int repeat,
                const std::vector<std::string>& triggers) {
  const std::string tuning = rt ? "fifo_pinned" : "normal";
  const std::string tag = "[repeat " + std::to_string(repeat + 1) + "/" + std::to_string(o.repeats) + "] " +
                          transport + "/" + tuning + "/security " + (secure ? "on" : "off") + ": ";
  json r{{"repeat", repeat}, {"phases", json::array()}};
  auto phase = [&](const std::string& name, const std::string& what) {
    const std::string load = load_average();
    progress(tag + what + " (load " + load + ")");
    r["phases"].push_back({{"phase", name}, {"loadavg", load}, {"start_ns", ctl::monotonic_ns()}});
  };
  char secs[32];
  std::snprintf(secs, sizeof(secs), "%g s", o.seconds);
  phase("a", std::string("(a) bare loop ") + secs);
  std::vector<std::string> settings;
  r["bare_loop"] = bare_loop(o, rt, settings);
  r["thread_settings"] = settings;
  json per_trigger = json::object();
  for (const auto& trig : triggers) {
    phase("bce_" + trig, "(b, c, e, f) controller, trigger " + trig + ", " + secs + " + " + std::to_string(kSwaps) +
                             " swaps + " + secs + " with a shadow policy");
    per_trigger[trig] = controller_run(o, rt, transport, secure, o.domain, trig);
  }
  phase("d", std::string("(d) ping-pong ") + secs);
  r["ping_pong"] = ping_pong(o, transport, secure, o.domain);
  for (auto& [trig, ctrl] : per_trigger.items()) ctrl["targets"] = targets_of(o, ctrl, r["bare_loop"], r["ping_pong"]);
  r["triggers"] = per_trigger;
  return r;
}

// Median (mean of the two middle values for an even count), min and max.
json spread(std::vector<double> v) {
  if (v.empty()) return json{{"n", 0}};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return json{{"n", n}, {"median", median}, {"min", v.front()}, {"max", v.back()}, {"values", v}};
}

// Per trigger: each target's median/min/max over the repeats and a verdict on the median.
json summarize(const json& repeats, const std::string& trig) {
  struct Target {
    const char* name;
    const char* key;
    double limit;
    bool strict;  // value must be < limit (else <=)
    const char* rule;
  };
  const Target targets[] = {
      {"lateness_p99_vs_bare", "lateness_p99_ratio_to_bare", 1.5, false, "median of ctrl/bare lateness p99 <= 1.5"},
      {"swap_misses_vs_bare", "swap_misses_ratio_to_bare", 1.0, false,
       "median of (misses/s during swaps) / (bare misses/s, floored at 1 per phase) <= 1"},
      {"e2e_p99_vs_ping_pong", "e2e_p99_ratio_to_ping_pong", 2.0, false, "median of e2e p99 / ping-pong p99 <= 2"},
      {"swap_latency_p99_us", "swap_latency_p99_us", 5000.0, true, "median of swap latency p99 < 5000 us"},
      {"shadow_lateness_p99_vs_bare", "shadow_lateness_p99_ratio_to_bare", 1.5, false,
       "median of ctrl-with-a-shadow/bare lateness p99 <= 1.5"},
  };
  json out = json::object();
  for (const auto& t : targets) {
    std::vector<double> v;
    int met = 0;
    for (const auto& r : repeats) {
      if (!r["triggers"].contains(trig)) continue;
      const double x = r["triggers"][trig]["targets"][t.key].get<double>();
      v.push_back(x);
      if (x > 0 || std::string(t.key) == "swap_misses_ratio_to_bare") {
        if (t.strict ? x < t.limit : x <= t.limit) ++met;
      }
    }
    json s = spread(v);
    const double med = s.value("median", 0.0);
    const bool measured = !v.empty() && (med > 0 || std::string(t.key) == "swap_misses_ratio_to_bare");
    s["rule"] = t.rule;
    s["met_in_repeats"] = met;
    s["verdict"] = measured && (t.strict ? med < t.limit : med <= t.limit) ? "met" : "not met";
    out[t.name] = s;
  }
  std::vector<double> nowait, e2e, pp, lat, bare, shadow_lat, exec_without, exec_with, shadow_exec, shadow_exec_ratio;
  for (const auto& r : repeats) {
    if (!r["triggers"].contains(trig)) continue;
    const auto& c = r["triggers"][trig];
    nowait.push_back(c["targets"]["e2e_without_cycle_wait_p99_ratio_to_ping_pong"].get<double>());
    e2e.push_back(c["end_to_end_us"].value("p99", 0.0));
    lat.push_back(c["controller"]["lateness_us"].value("p99", 0.0));
    pp.push_back(r["ping_pong"]["round_trip_us"].value("p99", 0.0));
    bare.push_back(r["bare_loop"]["lateness_us"].value("p99", 0.0));
    shadow_lat.push_back(c["shadow"]["lateness_us"].value("p99", 0.0));
    exec_without.push_back(c["controller"]["exec_us"].value("p99", 0.0));
    exec_with.push_back(c["shadow"]["exec_us"].value("p99", 0.0));
    shadow_exec.push_back(c["shadow"]["shadow_exec_us"].value("p99", 0.0));
    shadow_exec_ratio.push_back(c["targets"]["shadow_exec_p99_ratio_to_without"].get<double>());
  }
  out["info"] = {{"e2e_without_cycle_wait_p99_vs_ping_pong", spread(nowait)}, {"e2e_p99_us", spread(e2e)},
                 {"ping_pong_p99_us", spread(pp)}, {"controller_lateness_p99_us", spread(lat)},
                 {"bare_lateness_p99_us", spread(bare)},
                 {"shadow", {{"lateness_p99_us_with", spread(shadow_lat)}, {"lateness_p99_us_without", spread(lat)},
                             {"exec_p99_us_with", spread(exec_with)}, {"exec_p99_us_without", spread(exec_without)},
                             {"exec_p99_ratio_with_to_without", spread(shadow_exec_ratio)},
                             {"shadow_evaluation_p99_us", spread(shadow_exec)}}}};
  return out;
}

// The variant's entry of "runs": the fields of one single run as before (those of the
// first repeat, first trigger) so that existing scripts keep working, with "targets"
// now the medians over repeats, plus "repeats" and "summary".
json variant_entry(const Options& o, const std::string& transport, bool rt, bool secure, const json& repeats,
                   const std::vector<std::string>& triggers) {
  const json& first = repeats.at(0);
  const std::string& main_trigger = triggers.front();
  json r{{"transport", transport}, {"tuning", rt ? "fifo_pinned" : "normal"}, {"security", secure ? "on" : "off"},
         {"thread_settings", first["thread_settings"]}, {"bare_loop", first["bare_loop"]}};
  json ctrl = first["triggers"][main_trigger];
  ctrl.erase("targets");
  r.update(ctrl);
  r["ping_pong"] = first["ping_pong"];
  json summary = json::object();
  for (const auto& trig : triggers) summary[trig] = summarize(repeats, trig);
  const json& m = summary[main_trigger];
  auto med = [&](const char* name) { return m[name].value("median", 0.0); };
  auto med_key = [&](const char* key) {
    std::vector<double> v;
    for (const auto& rep : repeats) v.push_back(rep["triggers"][main_trigger]["targets"][key].get<double>());
    return spread(v).value("median", 0.0);
  };
  r["targets"] = {
      {"basis", "median over " + std::to_string(repeats.size()) + " repeats of same-repeat values, trigger " + main_trigger},
      {"lateness_p99_ratio_to_bare", med("lateness_p99_vs_bare")},
      {"lateness_p99_within_1_5x", m["lateness_p99_vs_bare"]["verdict"] == "met"},
      {"swap_misses_per_s", med_key("swap_misses_per_s")}, {"bare_misses_per_s", med_key("bare_misses_per_s")},
      {"swap_misses_ratio_to_bare", med("swap_misses_vs_bare")},
      {"swaps_add_no_misses", m["swap_misses_vs_bare"]["verdict"] == "met"},
      {"e2e_p99_ratio_to_ping_pong", med("e2e_p99_vs_ping_pong")},
      {"e2e_p99_within_2x", m["e2e_p99_vs_ping_pong"]["verdict"] == "met"},
      {"e2e_without_cycle_wait_p99_ratio_to_ping_pong",
       m["info"]["e2e_without_cycle_wait_p99_vs_ping_pong"].value("median", 0.0)},
      {"swap_latency_p99_us", med("swap_latency_p99_us")},
      {"swap_latency_p99_under_5ms", m["swap_latency_p99_us"]["verdict"] == "met"},
      {"shadow_lateness_p99_ratio_to_bare", med("shadow_lateness_p99_vs_bare")},
      {"shadow_lateness_p99_within_1_5x", m["shadow_lateness_p99_vs_bare"]["verdict"] == "met"}};
  r["repeats"] = repeats;
  r["summary"] = summary;
  (void)o;
  return r;
}

struct Variant {
  std::string transport;
  bool rt;
  bool secure;
};

// What security costs: per transport, tuning and trigger, the median over repeats of the
// same-repeat ratio secure / plain of the end-to-end p99 and of the swap latency p99.
json security_cost(const std::vector<Variant>& variants, const std::vector<json>& repeats,
                   const std::vector<std::string>& triggers) {
  json out = json::array();
  for (std::size_t on = 0; on < variants.size(); ++on) {
    if (!variants[on].secure) continue;
    for (std::size_t off = 0; off < variants.size(); ++off) {
      if (variants[off].secure || variants[off].transport != variants[on].transport ||
          variants[off].rt != variants[on].rt) {
        continue;
      }
      for (const auto& trig : triggers) {
        std::vector<double> e2e_on, e2e_off, swap_on, swap_off, e2e_ratio, swap_ratio, pp_ratio;
        for (std::size_t k = 0; k < repeats[on].size(); ++k) {
          const json& a = repeats[on][k]["triggers"][trig];
          const json& b = repeats[off][k]["triggers"][trig];
          const double ea = a["end_to_end_us"].value("p99", 0.0), eb = b["end_to_end_us"].value("p99", 0.0);
          const double sa = a["swap"]["latency_us"].value("p99", 0.0), sb = b["swap"]["latency_us"].value("p99", 0.0);
          const double pa = repeats[on][k]["ping_pong"]["round_trip_us"].value("p99", 0.0);
          const double pb = repeats[off][k]["ping_pong"]["round_trip_us"].value("p99", 0.0);
          e2e_on.push_back(ea);
          e2e_off.push_back(eb);
          swap_on.push_back(sa);
          swap_off.push_back(sb);
          if (ea > 0 && eb > 0) e2e_ratio.push_back(ea / eb);
          if (sa > 0 && sb > 0) swap_ratio.push_back(sa / sb);
          if (pa > 0 && pb > 0) pp_ratio.push_back(pa / pb);
        }
        out.push_back({{"transport", variants[on].transport},
                       {"tuning", variants[on].rt ? "fifo_pinned" : "normal"},
                       {"trigger", trig},
                       {"e2e_p99_us_on", spread(e2e_on)},
                       {"e2e_p99_us_off", spread(e2e_off)},
                       {"e2e_p99_ratio_on_to_off", spread(e2e_ratio)},
                       {"swap_latency_p99_us_on", spread(swap_on)},
                       {"swap_latency_p99_us_off", spread(swap_off)},
                       {"swap_latency_p99_ratio_on_to_off", spread(swap_ratio)},
                       {"ping_pong_p99_ratio_on_to_off", spread(pp_ratio)}});
      }
    }
  }
  return out;
}

void run(const Options& o) {
  if (!(o.rate_hz > 0 && o.rate_hz <= 20000)) throw UserError("--rate must be in (0, 20000] Hz");
  if (!(o.seconds > 0 && o.seconds <= 600)) throw UserError("--seconds must be in (0, 600]");
  if (o.repeats < 1 || o.repeats > 100) throw UserError("--repeats must be in 1..100, got " + std::to_string(o.repeats));
  if (o.plant_lead_us >= 1e6 / o.rate_hz) throw UserError("--plant-lead-us must be shorter than one period");
  std::vector<std::string> transports, tunings, triggers;
  if (o.transport == "both") transports = {"shm", "udp"};
  else if (o.transport == "shm" || o.transport == "udp") transports = {o.transport};
  else throw UserError("--transport must be shm, udp or both, got '" + o.transport + "'");
  if (o.tuning == "both") tunings = {"normal", "rt"};
  else if (o.tuning == "normal" || o.tuning == "rt") tunings = {o.tuning};
  else throw UserError("--tuning must be normal, rt or both, got '" + o.tuning + "'");
  if (o.trigger == "both") triggers = {"time", "observation"};
  else if (o.trigger == "time" || o.trigger == "observation") triggers = {o.trigger};
  else throw UserError("--trigger must be time, observation or both, got '" + o.trigger + "'");
  std::vector<bool> securities;
  if (o.security == "both") securities = {true, false};
  else if (o.security == "on" || o.security == "off") securities = {o.security == "on"};
  else throw UserError("--security must be on, off or both, got '" + o.security + "'");

  // Samples must cross the transport even though every participant is in this process.
  eprosima::fastrtps::LibrarySettingsAttributes lib;
  lib.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);

  const double per_repeat_s =
      static_cast<double>(transports.size() * tunings.size() * securities.size()) *
      (2.0 * o.seconds + 0.5 + static_cast<double>(triggers.size()) * (2.0 * o.seconds + kSwaps * 0.004 + 1.5));
  progress("about " + std::to_string(static_cast<int>(per_repeat_s * o.repeats / 60.0 + 0.5)) + " min: " +
           std::to_string(o.repeats) + " repeats x " +
           std::to_string(transports.size() * tunings.size() * securities.size()) +
           " variants x (a, " + std::to_string(triggers.size()) + " x (b, c, e, f), d)");
  const std::string load_begin = load_average();
  // Interleaved: repeat 1 of every variant, then repeat 2, ... so that a load spike
  // lands on one repeat of many variants instead of all repeats of one.
  std::vector<Variant> variants;
  for (const auto& t : transports) {
    for (const auto& tu : tunings) {
      for (const bool s : securities) variants.push_back({t, tu == "rt", s});
    }
  }
  std::vector<json> repeats(variants.size(), json::array());
  for (int k = 0; k < o.repeats; ++k) {
    for (std::size_t i = 0; i < variants.size(); ++i) {
      repeats[i].push_back(run_repeat(o, variants[i].transport, variants[i].rt, variants[i].secure, k, triggers));
    }
  }
  json runs = json::array();
  for (std::size_t i = 0; i < variants.size(); ++i) {
    runs.push_back(
        variant_entry(o, variants[i].transport, variants[i].rt, variants[i].secure, repeats[i], triggers));
  }
  json out{{"command", "bench controller"},
           {"rate_hz", o.rate_hz},
           {"seconds", o.seconds},
           {"repeats", o.repeats},
           {"triggers", triggers},
           {"swaps", kSwaps},
           {"plant_lead_us", o.plant_lead_us},
           {"loadavg_begin", load_begin},
           {"loadavg_end", load_average()},
           {"setup", "one process: controller node (RT, writer, policy/status threads, own participant), plant + "
                     "trainer participant, ping-pong pair; Fast DDS intraprocess delivery off; observation and "
                     "action best effort; fifo_pinned = SCHED_FIFO 80, RT and writer threads on CPU 1; phases "
                     "interleaved per repeat (a, b/c/e/f per trigger, d); f = a shadow policy beside the active one; per-run fields are the first repeat's, "
                     "\"targets\" are medians over repeats, \"summary\" has median/min/max and a verdict per "
                     "target and trigger; observation trigger: lateness = wake after the reader's post, deadline "
                     "misses only for watchdog-timeout cycles"},
           {"security", o.security},
           {"runs", runs}};
  if (securities.size() == 2) out["security_cost"] = security_cost(variants, repeats, triggers);
  if (o.json) {
    std::printf("%s\n", out.dump().c_str());
    return;
  }
  std::printf("| transport/tuning/security | trigger | lateness p99 / bare | swap misses / bare | "
              "e2e p99 / ping-pong | swap p99 us | with a shadow: lateness p99 / bare |\n"
              "|---|---|---|---|---|---|---|\n");
  for (const auto& r : runs) {
    for (const auto& [trig, sm] : r["summary"].items()) {
      auto cell = [&](const char* name) {
        const auto& x = sm[name];
        char buf[160];
        std::snprintf(buf, sizeof(buf), "%.2f [%.2f, %.2f] %s (%d/%zu)", x.value("median", 0.0), x.value("min", 0.0),
                      x.value("max", 0.0), x["verdict"].get<std::string>().c_str(), x["met_in_repeats"].get<int>(),
                      x.value("n", std::size_t{0}));
        return std::string(buf);
      };
      std::printf("| %s/%s/%s | %s | %s | %s | %s | %s | %s |\n", r["transport"].get<std::string>().c_str(),
                  r["tuning"].get<std::string>().c_str(), r["security"].get<std::string>().c_str(), trig.c_str(), cell("lateness_p99_vs_bare").c_str(),
                  cell("swap_misses_vs_bare").c_str(), cell("e2e_p99_vs_ping_pong").c_str(),
                  cell("swap_latency_p99_us").c_str(), cell("shadow_lateness_p99_vs_bare").c_str());
    }
  }
  // Each target's rule beside the verdicts above (the same for every variant).
  if (!runs.empty() && !runs[0]["summary"].empty()) {
    std::printf("\nRules (each cell: median [min, max] over repeats, verdict on the median, repeats that met it):\n");
    for (const auto& [name, target] : runs[0]["summary"].begin().value().items()) {
      if (target.contains("rule")) std::printf("- %s: %s\n", name.c_str(), target["rule"].get<std::string>().c_str());
    }
  }
  std::printf("\nShadow policy (same size as the active one), with / without, same run (median [min, max] over repeats)\n"
              "| transport/tuning/security | trigger | lateness p99 us with | without | exec p99 us with | without | "
              "exec with/without | shadow evaluation p99 us |\n|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : runs) {
    for (const auto& [trig, sm] : r["summary"].items()) {
      const auto& sh = sm["info"]["shadow"];
      auto med = [&](const char* k) { return sh[k].value("median", 0.0); };
      std::printf("| %s/%s/%s | %s | %.1f | %.1f | %.2f | %.2f | %.2f [%.2f, %.2f] | %.2f |\n",
                  r["transport"].get<std::string>().c_str(), r["tuning"].get<std::string>().c_str(),
                  r["security"].get<std::string>().c_str(), trig.c_str(), med("lateness_p99_us_with"),
                  med("lateness_p99_us_without"), med("exec_p99_us_with"), med("exec_p99_us_without"),
                  med("exec_p99_ratio_with_to_without"), sh["exec_p99_ratio_with_to_without"].value("min", 0.0),
                  sh["exec_p99_ratio_with_to_without"].value("max", 0.0), med("shadow_evaluation_p99_us"));
    }
  }
  if (!out.contains("security_cost")) return;
  std::printf("\nDDS Security, on / off (median [min, max] of same-repeat ratios)\n"
              "| transport/tuning | trigger | e2e p99 on us | e2e p99 off us | e2e p99 on/off | swap p99 on us | "
              "swap p99 off us | swap p99 on/off |\n|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : out["security_cost"]) {
    auto med = [&](const char* k) { return c[k].value("median", 0.0); };
    auto ratio = [&](const char* k) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.2f [%.2f, %.2f]", c[k].value("median", 0.0), c[k].value("min", 0.0),
                    c[k].value("max", 0.0));
      return std::string(buf);
    };
    std::printf("| %s/%s | %s | %.0f | %.0f | %s | %.0f | %.0f | %s |\n", c["transport"].get<std::string>().c_str(),
                c["tuning"].get<std::string>().c_str(), c["trigger"].get<std::string>().c_str(), med("e2e_p99_us_on"),
                med("e2e_p99_us_off"), ratio("e2e_p99_ratio_on_to_off").c_str(), med("swap_latency_p99_us_on"),
                med("swap_latency_p99_us_off"), ratio("swap_latency_p99_ratio_on_to_off").c_str());
  }
}

const Registrar kRegistrar{"bench controller", [](CLI::App& app) {
  CLI::App* bench = bench_group(app);
  auto* cmd = bench->add_subcommand("controller", "Real-time controller vs bare loop and raw DDS ping-pong, hot swap");
  auto o = std::make_shared<Options>();
  o->domain = dds::domain_from_env();
  cmd->add_option("--rate", o->rate_hz, "controller rate in Hz (default 1000)");
  cmd->add_option("--seconds", o->seconds, "seconds per measured phase (default 5)");
  cmd->add_option("--transport", o->transport, "shm, udp or both (default both)");
  cmd->add_option("--tuning", o->tuning, "normal, rt (SCHED_FIFO + pinning) or both (default both)");
  cmd->add_option("--domain", o->domain, "DDS domain id (default: FUZZYRL_DOMAIN or 90)");
  cmd->add_option("--plant-lead-us", o->plant_lead_us,
                  "plant publishes this long before each controller deadline (default 250); < 0: free phase");
  cmd->add_option("--repeats", o->repeats, "repeats of every phase, interleaved; targets use medians (default 5)");
  cmd->add_option("--trigger", o->trigger, "controller trigger: time, observation or both (default both)");
  o->security = dds::security_from_env() ? "on" : "off";
  cmd->add_option("--security", o->security,
                  "DDS Security: on, off or both, side by side with its cost (default on; off when "
                  "FUZZYRL_DDS_SECURITY=off)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
