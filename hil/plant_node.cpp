#include "hil/plant_node.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "hil/recorder.hpp"
#include "idl/dds_endpoints.hpp"
#include "idl/plant_ids.hpp"
#include "idl/topics.hpp"
#include "plants/episode_figures.hpp"
#include "plants/registry.hpp"

namespace fuzzyrl::hil {
namespace {

std::atomic<bool> g_stop{false};

// "1.5 s" rather than std::to_string's "1.500000".
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}


// What ended the wait for an answer or a tick.
enum class Wake { kReady, kReset, kStop, kTimeout };

class PlantNode {
 public:
  explicit PlantNode(const PlantNodeConfig& config)
      : cfg_(config),
        plant_(make_hil_plant(config.plant)),
        state_(plant_->make_state()),
        injector_(config.faults),
        obs_(plant_->observation_names().size()),
        action_(plant_->action_names().size(), 0.0) {
    validate();
    period_ = cfg_.period_s > 0 ? cfg_.period_s : plant_->control_period();
    has_success_ = plants::plant_info(cfg_.plant.name).has_goal;
    wire_id_ = dds::plant_wire_id(cfg_.plant.name);  // refuses a plant without one
    if (!cfg_.record_path.empty()) {
      recorder_ = std::make_unique<Recorder>(cfg_.record_path, plant_->observation_names(), plant_->action_names());
    }
    // Checked now, so a bad start state fails before any DDS traffic.
    for (std::size_t e = 0; e < cfg_.start_states.size(); ++e) start_episode(*plant_, *state_, cfg_.start_states, cfg_.seed, e);
  }

  PlantNodeSummary run() {
    sum_.start_ns = monotonic_ns();
    setup_dds();
    sum_.participant_ns = monotonic_ns();
    if (!wait_discovery() || !wait_policy()) return finish();
    const auto t0 = std::chrono::steady_clock::now();
    run_deadline_ = cfg_.duration_s > 0 ? t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                   std::chrono::duration<double>(cfg_.duration_s))
                                        : std::chrono::steady_clock::time_point::max();
    std::optional<msg::PlantCommand> command;
    for (std::uint64_t e = 0; e < cfg_.episodes; ++e) {
      if (cfg_.episodes_on_command && !command && !wait_command(e, command)) break;
      begin_episode(e, command);
      command.reset();
      const Wake end = cfg_.mode == Mode::kLockstep ? run_lockstep_episode(command) : run_realtime_episode(command);
      sum_.episodes.push_back(episode_);
      if (end == Wake::kStop || end == Wake::kTimeout) break;
    }
    if (sum_.stop_reason.empty()) sum_.stop_reason = "done";
    return finish();
  }

 private:
  void validate() const {
    if (cfg_.steps == 0) throw std::invalid_argument("steps must be >= 1");
    if (cfg_.episodes == 0) throw std::invalid_argument("episodes must be >= 1");
    if (!(cfg_.period_s >= 0) || !std::isfinite(cfg_.period_s)) throw std::invalid_argument("period must be >= 0 s");
    if (!(cfg_.discovery_timeout_s > 0)) throw std::invalid_argument("discovery_timeout must be > 0 s");
    if (!(cfg_.action_timeout_s > 0)) throw std::invalid_argument("action_timeout must be > 0 s");
    if (!(cfg_.resend_s > 0)) throw std::invalid_argument("resend must be > 0 s");
    if (!(cfg_.command_timeout_s > 0)) throw std::invalid_argument("command_timeout must be > 0 s");
  }

  void setup_dds() {
    dds_ = std::make_unique<dds::DdsNode>(cfg_.domain, "fuzzyrl-plant-" + cfg_.plant.name, dds::Role::kPlant);
    const bool lockstep = cfg_.mode == Mode::kLockstep;
    obs_writer_ = &dds_->make_writer<msg::Observation>(dds::observation_topic(cfg_.plant.name),
                                                       lockstep ? dds::qos::kObservationWriterLockstep : dds::qos::kObservationWriterRealtime);
    // Best effort here is compatible with a reliable or best-effort controller writer.
    action_reader_ = &dds_->make_reader<msg::Action>(dds::action_topic(cfg_.plant.name), dds::qos::kActionReader,
                                                     [this](const msg::Action& a) { on_action(a); });
    dds_->make_reader<msg::PlantCommand>(dds::plant_command_topic(cfg_.plant.name), dds::qos::kPlantCommandReader,
                                         [this](const msg::PlantCommand& c) { on_command(c); });
    if (cfg_.require_policy_version > 0) {
      dds_->make_reader<msg::ControllerStatus>(dds::kControllerStatusTopic, dds::qos::kStatusReaderBestEffort,
                                               [this](const msg::ControllerStatus& s) { on_status(s); });
    }
  }

  void on_action(const msg::Action& a) {
    const std::int64_t now = monotonic_ns();
    std::lock_guard lock(mutex_);
    actions_.push_back({a, now});
    cv_.notify_one();
  }
  void on_command(const msg::PlantCommand& c) {
    std::lock_guard lock(mutex_);
    commands_.push_back(c);
    cv_.notify_one();
  }
  void on_status(const msg::ControllerStatus& s) {
    if (s.plant() == cfg_.plant.name) active_version_.store(s.active_version());
  }

  bool wait_discovery() {
    // The controller is the only writer of actions and a reader of observations.
    const bool ok = dds::wait_for([&] { return g_stop || (action_reader_->matched() > 0 && obs_writer_->matched() > 0); },
                             std::chrono::duration<double>(cfg_.discovery_timeout_s));
    if (g_stop) {
      sum_.stop_reason = "stopped";
      return false;
    }
    if (!ok) {
      sum_.stop_reason = "no_controller";
      sum_.message = "no controller appeared within " + seconds(cfg_.discovery_timeout_s) + ": topic '" +
                     dds::action_topic(cfg_.plant.name) + "' has " + std::to_string(action_reader_->matched()) +
                     " writers, '" + dds::observation_topic(cfg_.plant.name) + "' has " +
                     std::to_string(obs_writer_->matched()) + " readers";
      return false;
    }
    sum_.matched_ns = monotonic_ns();
    return true;
  }

  bool wait_policy() {
    if (cfg_.require_policy_version == 0) return true;
    const bool ok = dds::wait_for([&] { return g_stop || active_version_.load() >= cfg_.require_policy_version; },
                             std::chrono::duration<double>(cfg_.policy_timeout_s));
    if (g_stop) {
      sum_.stop_reason = "stopped";
      return false;
    }
    if (!ok) {
      sum_.stop_reason = "no_policy";
      sum_.message = "the controller did not report policy version " + std::to_string(cfg_.require_policy_version) +
                     " active within " + seconds(cfg_.policy_timeout_s) + " (last seen " +
                     std::to_string(active_version_.load()) + ")";
    }
    return ok;
  }

  // The next queued command (mutex_ held). A command repeated with the command_seq of
  // the last one taken is dropped: the runner repeats a reset until it sees the episode
  // start, since a reliable volatile sample written just as discovery completes can be
  // missed by a reader that has not matched its writer yet.
  std::optional<msg::PlantCommand> next_command() {
    while (!commands_.empty()) {
      msg::PlantCommand c = commands_.front();
      commands_.pop_front();
      if (c.command_seq() != 0 && c.command_seq() == last_command_seq_) {
        ++sum_.commands_repeated;
        continue;
      }
      last_command_seq_ = c.command_seq();
      ++sum_.commands;
      return c;
    }
    return std::nullopt;
  }

  // Episodes on command: waits for the reset that starts episode `e`. Until it comes,
  // the last observation goes out again every resend_s (see PlantNodeConfig).
  bool wait_command(std::uint64_t e, std::optional<msg::PlantCommand>& command) {
    const std::int64_t start = monotonic_ns();
    const std::int64_t give_up = start + static_cast<std::int64_t>(cfg_.command_timeout_s * 1e9);
    std::int64_t resend_at = start + static_cast<std::int64_t>(cfg_.resend_s * 1e9);
    for (;;) {
      if (g_stop) {
        sum_.stop_reason = "stopped";
        return false;
      }
      injector_.release_due(monotonic_ns(), release_fn());
      {
        std::lock_guard lock(mutex_);
        if (auto c = next_command()) {
          command = *c;
          return true;
        }
      }
      // Answers to the resent observation are not awaited: drop them (counted).
      drain_actions([&](const msg::Action&) { ++sum_.actions_ignored; });
      const std::int64_t now = monotonic_ns();
      if (now >= give_up) {
        sum_.stop_reason = "no_command";
        sum_.message = "no reset command for episode " + std::to_string(e) + " on '" +
                       dds::plant_command_topic(cfg_.plant.name) + "' within " + seconds(cfg_.command_timeout_s);
        return false;
      }
      if (e > 0 && now >= resend_at && !injector_.pending()) {
        ++sum_.resends;
        submit_current();
        resend_at = now + static_cast<std::int64_t>(cfg_.resend_s * 1e9);
      }
      sleep_until(std::min({resend_at, give_up, injector_.next_release_ns()}));
    }
  }

  void begin_episode(std::uint64_t e, const std::optional<msg::PlantCommand>& command) {
    episode_ = EpisodeResult{};
    episode_.episode = e;
    figures_ = plants::EpisodeFigures{};
    step_in_episode_ = 0;
    if (command && command->has_state() && plant_->full_state_size() <= command->state().size()) {
      plant_->set_full_state(*state_, std::span<const double>(command->state().data(), plant_->full_state_size()),
                             command->seed());
    } else if (command) {
      plant_->reset(*state_, command->seed());
    } else {
      start_episode(*plant_, *state_, cfg_.start_states, cfg_.seed, e);
    }
    plant_->observe(*state_, obs_);
    // The recording shows which reset started the episode: "command:<command_seq>".
    record_simple("reset", 0.0, {}, command ? "command:" + std::to_string(command->command_seq()) : "");
    publish(0.0);
  }

  // One lockstep episode: every step waits for the answer to the last observation.
  Wake run_lockstep_episode(std::optional<msg::PlantCommand>& command) {
    for (std::uint64_t k = 0; k < cfg_.steps; ++k) {
      const Wake w = wait_answer(command);
      if (w != Wake::kReady) return w;
      do_step(true);
    }
    return Wake::kReady;
  }

  Wake run_realtime_episode(std::optional<msg::PlantCommand>& command) {
    const auto period_ns = static_cast<std::int64_t>(std::llround(period_ * 1e9));
    std::int64_t tick = monotonic_ns() + period_ns;
    for (std::uint64_t k = 0; k < cfg_.steps; ++k) {
      const Wake w = wait_tick(tick, command);
      if (w != Wake::kReady) return w;
      const std::int64_t now = monotonic_ns();
      const double late_us = static_cast<double>(now - tick) / 1e3;
      sum_.late_ns.add(now - tick);
      do_step(fresh_, late_us);
      if (!fresh_) ++sum_.stale_steps;
      fresh_ = false;
      tick += period_ns;
      // A late step is counted and the schedule skips ahead instead of bursting.
      if (now - tick > 0) {
        ++sum_.deadline_misses;
        tick += ((now - tick) / period_ns + 1) * period_ns;
      }
    }
    return Wake::kReady;
  }

  // Lockstep: waits until the action answering `seq_` arrives (into action_).
  Wake wait_answer(std::optional<msg::PlantCommand>& command) {
    const std::int64_t start = monotonic_ns();
    std::int64_t resend_at = start + static_cast<std::int64_t>(cfg_.resend_s * 1e9);
    const std::int64_t give_up = start + static_cast<std::int64_t>(cfg_.action_timeout_s * 1e9);
    for (;;) {
      if (auto w = common_checks(command)) return *w;
      bool answered = false;
      drain_actions([&](const msg::Action& a) {
        if (a.obs_seq() == seq_ && !answered) {
          answered = true;
          take_action(a);
        } else {
          ++sum_.actions_ignored;
        }
      });
      if (answered) return Wake::kReady;
      const std::int64_t now = monotonic_ns();
      if (now >= give_up) {
        sum_.stop_reason = "no_action";
        sum_.message = "no action answered observation " + std::to_string(seq_) + " within " +
                       seconds(cfg_.action_timeout_s);
        return Wake::kTimeout;
      }
      if (now >= resend_at && !injector_.pending()) {
        ++sum_.resends;
        submit_current();
        resend_at = now + static_cast<std::int64_t>(cfg_.resend_s * 1e9);
      }
      sleep_until(std::min({resend_at, give_up, injector_.next_release_ns()}));
    }
  }

  // Real time: serves the network until `tick`, keeping the latest action.
  Wake wait_tick(std::int64_t tick, std::optional<msg::PlantCommand>& command) {
    for (;;) {
      if (auto w = common_checks(command)) return *w;
      drain_actions([&](const msg::Action& a) {
        take_action(a);
        fresh_ = true;
      });
      if (monotonic_ns() >= tick) return Wake::kReady;
      sleep_until(std::min(tick, injector_.next_release_ns()));
    }
  }

  // Stop request, duration, reset command, and due injector releases.
  std::optional<Wake> common_checks(std::optional<msg::PlantCommand>& command) {
    if (g_stop) {
      sum_.stop_reason = "stopped";
      return Wake::kStop;
    }
    if (std::chrono::steady_clock::now() >= run_deadline_) {
      sum_.stop_reason = "duration";
      return Wake::kStop;
    }
    injector_.release_due(monotonic_ns(), release_fn());
    std::lock_guard lock(mutex_);
    if (auto c = next_command()) {
      command = *c;
      return Wake::kReset;
    }
    return std::nullopt;
  }

  template <typename F>
  void drain_actions(F&& f) {
    std::deque<std::pair<msg::Action, std::int64_t>> got;
    {
      std::lock_guard lock(mutex_);
      got.swap(actions_);
    }
    for (auto& [a, arrival] : got) {
      ++sum_.actions_received;
      if (sum_.first_action_ns == 0) sum_.first_action_ns = arrival;
      if (a.hold()) ++sum_.hold_actions;
      const double e2e = static_cast<double>(arrival - a.obs_stamp_ns()) / 1e3;
      sum_.e2e_ns.add(arrival - a.obs_stamp_ns());
      if (recorder_) {
        RecordRow r;
        r.kind = "act";
        r.episode = episode_.episode;
        r.step = step_in_episode_;
        r.seq = a.obs_seq();
        r.stamp_ns = a.stamp_ns();
        r.policy_version = a.policy_version();
        r.hold = a.hold() ? 1 : 0;
        r.e2e_us = e2e;
        r.action = std::span<const double>(a.values().data(), std::min<std::size_t>(a.n_values(), action_.size()));
        recorder_->write(r);
      }
      f(a);
    }
  }

  void take_action(const msg::Action& a) {
    const std::size_t n = std::min<std::size_t>(a.n_values(), action_.size());
    for (std::size_t i = 0; i < n; ++i) action_[i] = a.values()[i];
    last_version_ = a.policy_version();
    last_hold_ = a.hold();
  }

  void do_step(bool fresh, double late_us = 0.0) {
    const plants::StepResult r = plant_->step(*state_, action_, obs_);
    const double reward = r.status == plants::StepStatus::kOk ? r.reward : 0.0;
    ++step_in_episode_;
    ++sum_.steps;
    figures_.add(reward);
    episode_.steps = figures_.steps;
    episode_.ret = figures_.ret;
    episode_.penalty_steps = figures_.penalty_steps;
    episode_.success = has_success_ && figures_.held_goal(cfg_.steps);
    std::string events = fresh ? "" : "stale_action";
    if (r.status != plants::StepStatus::kOk) events = "invalid_action";
    RecordRow row = base_row("step", reward);
    row.events = events;
    row.late_us = late_us;
    row.policy_version = last_version_;
    row.hold = last_hold_ ? 1 : 0;
    row.obs = obs_;
    row.action = action_;
    if (recorder_) recorder_->write(row);
    publish(reward);
  }

  RecordRow base_row(const char* kind, double reward) const {
    RecordRow r;
    r.kind = kind;
    r.episode = episode_.episode;
    r.step = step_in_episode_;
    r.seq = seq_ + (std::string(kind) == "step" ? 1 : 0);
    r.sim_time = static_cast<double>(step_in_episode_) * plant_->control_period();
    r.reward = reward;
    return r;
  }

  void record_simple(const char* kind, double reward, std::span<const double> action, const std::string& events) {
    if (!recorder_) return;
    RecordRow r = base_row(kind, reward);
    r.seq = seq_ + 1;
    r.events = events;
    r.obs = obs_;
    r.action = action;
    recorder_->write(r);
  }

  // A new observation: the next sequence number, through the injector.
  void publish(double reward) {
    ++seq_;
    current_ = msg::Observation{};
    current_.plant(wire_id_);
    current_.seq(seq_);
    current_.episode(episode_.episode);
    current_.sim_time(static_cast<double>(step_in_episode_) * plant_->control_period());
    current_.n_values(static_cast<std::uint32_t>(obs_.size()));
    for (std::size_t i = 0; i < obs_.size(); ++i) current_.values()[i] = obs_[i];
    current_.reward(reward);
    submit_current();
  }

  void submit_current() {
    const std::int64_t now = monotonic_ns();
    current_.stamp_ns(now);
    const unsigned events = injector_.submit(current_, step_in_episode_, now);
    if ((events & kEventDropped) != 0 && recorder_) {
      RecordRow r = base_row("drop", current_.reward());
      r.seq = current_.seq();
      r.stamp_ns = now;
      r.events = describe_events(events);
      r.obs = std::span<const double>(current_.values().data(), obs_.size());
      recorder_->write(r);
    }
    injector_.release_due(now, release_fn());
  }

  FaultInjector::Release release_fn() {
    return [this](const msg::Observation& s, unsigned events, bool duplicate) {
      msg::Observation out = s;
      // The stamp is the moment it goes on the wire, so end-to-end times include no
      // injected delay twice.
      out.stamp_ns(monotonic_ns());
      obs_writer_->write(out);
      if (!recorder_) return;
      RecordRow r;
      r.kind = "obs";
      r.episode = out.episode();
      r.step = step_in_episode_;
      r.seq = out.seq();
      r.sim_time = out.sim_time();
      r.stamp_ns = out.stamp_ns();
      r.events = describe_events(events);
      r.copy = duplicate ? 1 : 0;
      r.reward = out.reward();
      r.obs = std::span<const double>(out.values().data(), obs_.size());
      recorder_->write(r);
    };
  }

  void sleep_until(std::int64_t t_ns) {
    // Bounded so stop requests and commands are seen within a few ms.
    const std::int64_t now = monotonic_ns();
    const std::int64_t wait = std::clamp<std::int64_t>(t_ns - now, 0, 5'000'000);
    std::unique_lock lock(mutex_);
    if (!actions_.empty() || !commands_.empty()) return;
    cv_.wait_for(lock, std::chrono::nanoseconds(wait));
  }

  PlantNodeSummary finish() {
    // Whatever the injector still holds goes out, so nothing submitted is lost.
    if (dds_) injector_.flush(release_fn());
    sum_.faults = injector_.counters();
    if (recorder_) sum_.recorded_rows = recorder_->rows();
    return sum_;
  }

  PlantNodeConfig cfg_;
  std::unique_ptr<plants::Plant> plant_;
  std::unique_ptr<plants::PlantState> state_;
  FaultInjector injector_;
  std::unique_ptr<Recorder> recorder_;
  std::vector<double> obs_;
  std::vector<double> action_;
  double period_ = 0.02;
  bool has_success_ = false;
  std::uint32_t wire_id_ = 0;  // the plant id its samples carry

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<msg::Action, std::int64_t>> actions_;
  std::deque<msg::PlantCommand> commands_;
  std::atomic<std::uint64_t> active_version_{0};

  std::unique_ptr<dds::DdsNode> dds_;
  dds::Writer<msg::Observation>* obs_writer_ = nullptr;
  dds::Reader<msg::Action>* action_reader_ = nullptr;

  PlantNodeSummary sum_;
  EpisodeResult episode_;
  plants::EpisodeFigures figures_;  // of episode_, step by step
  std::uint64_t step_in_episode_ = 0;
  std::uint64_t seq_ = 0;
  msg::Observation current_;
  bool fresh_ = false;
  std::uint64_t last_version_ = 0;
  bool last_hold_ = false;
  std::uint64_t last_command_seq_ = 0;
  std::chrono::steady_clock::time_point run_deadline_;
};

}  // namespace

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Mode parse_mode(const std::string& text) {
  if (text == "lockstep") return Mode::kLockstep;
  if (text == "realtime") return Mode::kRealtime;
  throw std::invalid_argument("mode must be 'lockstep' or 'realtime', got '" + text + "'");
}

const char* mode_name(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }

void request_plant_node_stop() { g_stop.store(true); }

PlantNodeSummary run_plant_node(const PlantNodeConfig& config) {
  g_stop.store(false);
  PlantNode node(config);
  return node.run();
}

nlohmann::json PlantNodeSummary::to_json() const {
  auto pct = [](const policy::Histogram& h) {
    auto us = [&](std::uint64_t ns) {
      return h.count() == 0 ? nlohmann::json(nullptr) : nlohmann::json(static_cast<double>(ns) / 1e3);
    };
    return nlohmann::json{{"count", h.count()}, {"p50", us(h.quantile(0.5))}, {"p99", us(h.quantile(0.99))},
                          {"p999", us(h.quantile(0.999))}, {"max", us(h.max())}};
  };
  nlohmann::json eps = nlohmann::json::array();
  for (const auto& e : episodes) {
    eps.push_back({{"episode", e.episode}, {"steps", e.steps}, {"return", e.ret},
                   {"penalty", e.penalty_steps}, {"success", e.success}});
  }
  auto rel_ms = [&](std::int64_t t) {
    return t == 0 ? nlohmann::json(nullptr) : nlohmann::json(static_cast<double>(t - start_ns) / 1e6);
  };
  return nlohmann::json{
      {"stop_reason", stop_reason},
      {"message", message},
      {"episodes", eps},
      {"steps", steps},
      {"stale_steps", stale_steps},
      {"deadline_misses", deadline_misses},
      {"resends", resends},
      {"actions_received", actions_received},
      {"actions_ignored", actions_ignored},
      {"hold_actions", hold_actions},
      {"commands", commands},
      {"commands_repeated", commands_repeated},
      {"recorded_rows", recorded_rows},
      {"faults",
       {{"submitted", faults.submitted}, {"released", faults.released}, {"dropped", faults.dropped},
        {"duplicated", faults.duplicated}, {"reordered", faults.reordered}, {"nan", faults.nan},
        {"stuck", faults.stuck}, {"delayed", faults.delayed}}},
      {"e2e_us", pct(e2e_ns)},
      {"late_us", pct(late_ns)},
      {"start_ns", start_ns},
      {"participant_ms", rel_ms(participant_ns)},
      {"matched_ms", rel_ms(matched_ns)},
      {"first_action_ms", rel_ms(first_action_ns)},
  };
}

}  // namespace fuzzyrl::hil
