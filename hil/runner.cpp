#include "hil/runner.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "hil/controller_status.hpp"
#include "hil/process.hpp"
#include "hil/recorder.hpp"
#include "hil/rollout.hpp"
#include "hil/verdict.hpp"
#include "idl/dds_endpoints.hpp"
#include "idl/policy_msg.hpp"
#include "idl/topics.hpp"
#include "plants/episode_figures.hpp"
#include "plants/registry.hpp"
#include "rt_controller/policy/policy_json.hpp"

namespace fuzzyrl::hil {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_between(std::int64_t a_ns, std::int64_t b_ns) { return static_cast<double>(b_ns - a_ns) / 1e6; }

std::string tail_of(const std::string& path, std::size_t max_chars = 600) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  return s.size() > max_chars ? s.substr(s.size() - max_chars) : s;
}

// What the runner hears on the status topic, with arrival times.
struct StatusLog {
  std::mutex mutex;
  std::vector<std::pair<std::int64_t, msg::ControllerStatus>> samples;
  std::optional<msg::ControllerStatus> latest() {
    std::lock_guard lock(mutex);
    if (samples.empty()) return std::nullopt;
    return samples.back().second;
  }
  std::size_t size() {
    std::lock_guard lock(mutex);
    return samples.size();
  }
};

// A copy of `good` that the controller must reject, of the given kind.
policy::Policy make_invalid_policy(const policy::Policy& good, const std::string& kind) {
  policy::Policy bad = good;
  bad.version = good.version + 1;
  bad.provenance_json = R"({"fault":"invalid_policy","kind":")" + kind + "\"}";
  auto first_dim = [&]() -> policy::Membership* {
    for (auto& b : bad.rule_bases)
      for (auto& r : b.rules)
        if (!r.dims.empty()) return &r.dims.front();
    return nullptr;
  };
  if (kind == "wrong_plant") {
    for (const std::string& other : plants::plant_names()) {
      if (other != good.plant) {
        bad.plant = other;
        break;
      }
    }
  } else if (kind == "old_version") {
    bad.version = good.version > 1 ? good.version - 1 : 0;
  } else if (kind == "unknown_input") {
    if (auto* d = first_dim()) d->input = "no_such_input";
  } else {  // nan_sigma
    if (auto* d = first_dim()) {
      d->sigma = std::nan("");
    } else if (!bad.rule_bases.empty() && !bad.rule_bases[0].rules.empty()) {
      bad.rule_bases[0].rules[0].output = std::nan("");
    }
  }
  return bad;
}

std::string join_state(const std::vector<double>& s) {
  std::ostringstream os;
  os.precision(17);
  for (std::size_t i = 0; i < s.size(); ++i) os << (i ? "," : "") << s[i];
  return os.str();
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string window_arg(const FaultWindow& w) {
  return std::to_string(w.from_step) + ":" +
         (w.until_step == std::numeric_limits<std::uint64_t>::max() ? std::string() : std::to_string(w.until_step));
}

class Runner {
 public:
  Runner(const Scenario& s, const RunOptions& o) : s_(s), o_(o) {}

  nlohmann::json run() {
    fs::create_directories(o_.out_dir);
    dir_ = fs::absolute(o_.out_dir).string();
    fs::copy_file(s_.source, dir_ + "/scenario.toml", fs::copy_options::overwrite_existing);
    policy_ = policy::read_policy_file(s_.policy_path);
    if (policy_.plant != s_.plant.name) {
      throw ScenarioError(s_.source + ": policy: '" + s_.policy_path + "' is a policy for '" + policy_.plant +
                          "', the scenario runs '" + s_.plant.name + "'");
    }
    report_["scenario"] = s_.name;
    report_["plant"] = s_.plant.name;
    report_["mode"] = mode_name(s_.mode);
    report_["run_dir"] = dir_;
    report_["domain"] = o_.domain;
    report_["policy"] = {{"file", s_.policy_path}, {"version", policy_.version}};
    if (s_.shadow.enabled) load_shadow_candidate();
    try {
      execute();
      report_["ok"] = error_.empty();
    } catch (const std::exception& e) {
      error_ = e.what();
      report_["ok"] = false;
    }
    shutdown();
    if (!error_.empty()) report_["error"] = error_;
    build_report();
    write_report();
    if (o_.plots) make_plots();
    write_report();
    return report_;
  }

 private:
  void execute() {
    write_controller_config();
    dds_ = std::make_unique<dds::DdsNode>(o_.domain, "fuzzyrl-hil-runner", dds::Role::kHarness);
    policy_writer_ = &dds_->make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
    // Its own writer: the active one keeps offering the active policy to a restarted controller.
    if (s_.shadow.enabled) shadow_writer_ = &dds_->make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
    dds_->make_reader<msg::ControllerStatus>(dds::kControllerStatusTopic, dds::qos::kStatusReader,
                                             [this](const msg::ControllerStatus& st) {
                                               std::lock_guard lock(status_.mutex);
                                               status_.samples.emplace_back(monotonic_ns(), st);
                                             });
    {
      auto plant = make_hil_plant(s_.plant);
      control_period_s_ = plant->control_period();
      command_states_ = s_.start_states;
      if (!s_.start_from.empty()) command_states_.push_back(start_from_state(*plant));
    }
    command_writer_ =
        &dds_->make_writer<msg::PlantCommand>(dds::plant_command_topic(s_.plant.name), dds::qos::kPlantCommandWriter);
    monitor_ = &dds_->make_reader<msg::Observation>(dds::observation_topic(s_.plant.name), dds::qos::kObservationRecorder,
                                                    [this](const msg::Observation& o) { on_monitored(o); });
    // Transient local: the controller gets it whenever it (re)joins.
    policy_writer_->write(dds::to_msg(policy_));
    start_controller("controller");
    if (!wait_controller_ready("controller")) return;
    start_plant("plant");
    if (!wait_plant_seen()) return;
    supervise();
  }

  std::vector<double> start_from_state(const plants::Plant& plant) const {
    const auto colon = s_.start_from.rfind(':');
    return state_from_dataset(plant, s_.start_from.substr(0, colon), std::stoull(s_.start_from.substr(colon + 1)));
  }

  // The observation at the last step of episode e (or a resend of it) ends that
  // episode for the command driver.
  void on_monitored(const msg::Observation& o) {
    if (first_obs_ns_.load() == 0) first_obs_ns_.store(monotonic_ns());
    monitored_.fetch_add(1);
    auto raise_to = [](std::atomic<std::uint64_t>& a, std::uint64_t v) {
      std::uint64_t prev = a.load();
      while (prev < v && !a.compare_exchange_weak(prev, v)) {
      }
    };
    raise_to(episodes_started_, o.episode() + 1);
    const auto step = static_cast<std::uint64_t>(std::llround(o.sim_time() / control_period_s_));
    raise_to(steps_seen_, o.episode() * s_.steps + std::min(step, s_.steps));
    if (step >= s_.steps) raise_to(episodes_done_, o.episode() + 1);
  }

  // episode_start = "command": the reset of episode `next_command_` goes out once the
  // plant's command reader is matched and the previous episode has ended. The state
  // and seed are those the plant would have used by itself (hil/episodes.hpp), so the
  // run equals the in-process rollout either way.
  // Until the plant is seen in episode e, the same reset goes out again every 0.3 s
  // (the plant node takes one command_seq once).
  void drive_episodes() {
    if (!s_.episodes_on_command) return;
    const std::int64_t now = monotonic_ns();
    if (next_command_ > 0 && episodes_started_.load() < next_command_ && now - last_command_ns_ >= 300'000'000) {
      send_reset(next_command_ - 1, true);
      return;
    }
    if (next_command_ >= s_.episodes) return;
    if (command_writer_->matched() == 0 || episodes_done_.load() < next_command_) return;
    send_reset(next_command_++, false);
  }

  void send_reset(std::uint64_t e, bool repeat) {
    last_command_ns_ = monotonic_ns();
    if (repeat) ++commands_repeated_;
    msg::PlantCommand c;
    c.command_seq(e + 1);
    c.kind("reset");
    c.seed(episode_seed(s_.seed, e));
    if (!command_states_.empty()) {
      const auto& st = command_states_[e % command_states_.size()];
      c.has_state(true);
      for (std::size_t i = 0; i < st.size() && i < c.state().size(); ++i) c.state()[i] = st[i];
    } else {
      c.has_state(false);
    }
    command_writer_->write(c);
    event(repeat ? "reset_repeated" : "reset", plant_tag_,
          "episode " + std::to_string(e) + ", command_seq " + std::to_string(e + 1));
  }

  void write_controller_config() {
    std::ofstream out(dir_ + "/controller.toml");
    out << "# written by fuzzyrl hil run from " << s_.source << " [controller]\n";
    out << "plant = \"" << s_.plant.name << "\"\n" << s_.controller_toml << "\n";
  }

  void start_controller(const std::string& tag) {
    controller_ = ChildProcess{};
    controller_.start({controller_executable(), "--config", dir_ + "/controller.toml", "--domain",
                       std::to_string(o_.domain)},
                      dir_ + "/" + tag + ".out", dir_ + "/" + tag + ".log");
    controller_log_ = dir_ + "/" + tag + ".log";
    status_seen_before_ = status_.size();
    event("start", tag, "");
  }

  // Bounded: a status sample from the new controller, then the scenario's policy active.
  bool wait_controller_ready(const std::string& tag) {
    const std::int64_t t0 = controller_.start_ns();
    const std::size_t before = status_seen_before_;
    const bool seen = dds::wait_for([&] { return status_.size() > before || !controller_.running(); },
                               std::chrono::duration<double>(s_.discovery_timeout_s));
    if (!seen || !controller_.running()) {
      error_ = tag + " did not show up: no sample on '" + std::string(dds::kControllerStatusTopic) + "' within " +
               num(s_.discovery_timeout_s) + " s" + (controller_.running() ? "" : " (the process exited)") +
               "; its log ends: " + tail_of(controller_log_);
      return false;
    }
    startup_[tag + "_first_status_ms"] = ms_between(t0, monotonic_ns());
    std::string rejection;
    const bool active = dds::wait_for(
        [&] {
          auto st = status_.latest();
          if (st && st->last_rejected_version() == policy_.version && st->rejections() > 0) {
            rejection = st->last_rejection_reason();
            return true;
          }
          return st && st->active_version() == policy_.version;
        },
        std::chrono::duration<double>(s_.discovery_timeout_s));
    if (!rejection.empty()) {
      error_ = "the controller rejected policy version " + std::to_string(policy_.version) + ": " + rejection;
      return false;
    }
    if (!active) {
      error_ = tag + " did not take up policy version " + std::to_string(policy_.version) + " within " +
               num(s_.discovery_timeout_s) + " s";
      return false;
    }
    startup_[tag + "_policy_active_ms"] = ms_between(t0, monotonic_ns());
    return true;
  }

  std::vector<std::string> plant_args(const std::string& tag) {
    std::vector<std::string> a{self_executable(), "plant", "run", "--plant", s_.plant.name, "--mode",
                               mode_name(s_.mode), "--seed", std::to_string(s_.seed), "--steps",
                               std::to_string(s_.steps), "--episodes", std::to_string(s_.episodes), "--domain",
                               std::to_string(o_.domain), "--record", dir_ + "/" + recording_name(tag), "--json",
                               "--require-policy", std::to_string(policy_.version), "--discovery-timeout",
                               num(s_.discovery_timeout_s)};
    if (s_.episodes_on_command) {
      // The first reset follows discovery and the policy wait on the runner's side.
      a.insert(a.end(), {"--episodes-on-command", "--command-timeout", num(std::max(10.0, 2 * s_.discovery_timeout_s))});
    }
    if (s_.period_s > 0) a.insert(a.end(), {"--period", num(s_.period_s)});
    if (s_.duration_s > 0) a.insert(a.end(), {"--duration", num(s_.duration_s)});
    if (s_.plant.name == "ib") {
      a.insert(a.end(), {"--setpoint", num(s_.plant.ib_setpoint)});
      if (!s_.plant.ib_stationary) a.push_back("--nonstationary");
    }
    for (const auto& st : s_.start_states) a.insert(a.end(), {"--init", join_state(st)});
    if (!s_.start_from.empty()) a.insert(a.end(), {"--start-from", s_.start_from});
    const auto& f = s_.faults;
    a.insert(a.end(), {"--fault-seed", std::to_string(f.seed)});
    auto rated = [&](const FaultWindow& w, const char* opt, const char* window_opt) {
      if (w.rate <= 0) return;
      a.insert(a.end(), {opt, num(w.rate), window_opt, window_arg(w)});
    };
    rated(f.drop, "--drop", "--drop-window");
    rated(f.duplicate, "--duplicate", "--duplicate-window");
    rated(f.reorder, "--reorder", "--reorder-window");
    rated(f.nan, "--nan", "--nan-window");
    if (f.reorder.rate > 0) a.insert(a.end(), {"--reorder-delay", num(f.reorder_delay_s)});
    if (f.stuck_enabled) a.insert(a.end(), {"--stuck", window_arg(f.stuck)});
    if (f.delay_s > 0) a.insert(a.end(), {"--delay", num(f.delay_s)});
    if (f.jitter_s > 0) a.insert(a.end(), {"--jitter", num(f.jitter_s)});
    return a;
  }

  static std::string recording_name(const std::string& tag) {
    return tag == "plant" ? "recording.csv" : "recording." + tag.substr(tag.find('.') + 1) + ".csv";
  }

  void start_plant(const std::string& tag) {
    plant_tag_ = tag;
    steps_seen_.store(0);  // a restarted plant node runs its episodes from the start
    plant_ = ChildProcess{};
    plant_.start(plant_args(tag), dir_ + "/" + tag + ".json", dir_ + "/" + tag + ".log");
    plant_tags_.push_back(tag);
    if (first_plant_spawn_ns_ == 0) first_plant_spawn_ns_ = plant_.start_ns();
    event("start", tag, "");
  }

  bool wait_plant_seen() {
    const bool seen = dds::wait_for([&] { return monitor_->matched() > 0 || !plant_.running(); },
                               std::chrono::duration<double>(s_.discovery_timeout_s));
    if (!seen || !plant_.running()) {
      // A plant that finished very fast has exited normally; that is not a failure.
      if (!plant_.running() && plant_.exit_code() == 0) return true;
      error_ = "the plant node did not show up on '" + dds::observation_topic(s_.plant.name) + "' within " +
               num(s_.discovery_timeout_s) + " s" + (plant_.running() ? "" : " (the process exited)") +
               "; its log ends: " + tail_of(dir_ + "/" + plant_tag_ + ".log");
      return false;
    }
    startup_["plant_matched_ms"] = ms_between(plant_.start_ns(), monotonic_ns());
    return true;
  }

  // Until the plant node finishes: scheduled faults, bounded by the scenario timeout.
  void supervise() {
    const auto deadline = Clock::now() + std::chrono::duration<double>(s_.timeout_s);
    enum class Phase { kIdle, kDown, kRestarted };
    Phase ctrl = Phase::kIdle, plant = Phase::kIdle;
    std::int64_t ctrl_down_ns = 0, plant_down_ns = 0;
    bool invalid_sent = false;
    for (;;) {
      const bool plant_running = plant_.running();
      if (!plant_running && plant != Phase::kDown) break;
      if (Clock::now() >= deadline) {
        error_ = "the run did not finish within timeout = " + num(s_.timeout_s) + " s";
        break;
      }
      const std::int64_t now = monotonic_ns();
      const std::int64_t t0 = first_obs_ns_.load();
      const double t = t0 == 0 ? -1.0 : static_cast<double>(now - t0) / 1e9;
      if (s_.controller_restart.enabled && ctrl == Phase::kIdle && t >= s_.controller_restart.at_s) {
        controller_.kill_now();
        event("kill", "controller", "SIGKILL");
        ctrl = Phase::kDown;
        ctrl_down_ns = now;
      } else if (ctrl == Phase::kDown && now - ctrl_down_ns >= static_cast<std::int64_t>(s_.controller_restart.down_s * 1e9)) {
        start_controller("controller.2");
        ctrl = Phase::kRestarted;
        const std::int64_t restart_ns = monotonic_ns();
        if (wait_controller_ready("controller.2")) {
          reaction("controller_restart", "policy_restored",
                   ms_between(restart_ns, monotonic_ns()),
                   "the restarted controller took up version " + std::to_string(policy_.version) +
                       " from the transient-local policy topic");
        }
      }
      if (s_.plant_restart.enabled && plant == Phase::kIdle && t >= s_.plant_restart.at_s) {
        plant_.kill_now();
        event("kill", plant_tag_, "SIGKILL");
        plant = Phase::kDown;
        plant_down_ns = now;
      } else if (plant == Phase::kDown && now - plant_down_ns >= static_cast<std::int64_t>(s_.plant_restart.down_s * 1e9)) {
        const std::uint64_t before = monitored_.load();
        const std::int64_t restart_ns = monotonic_ns();
        start_plant("plant.2");
        plant = Phase::kRestarted;
        if (dds::wait_for([&] { return monitored_.load() > before || !plant_.running(); },
                     std::chrono::duration<double>(s_.discovery_timeout_s))) {
          reaction("plant_restart", "observations_resumed", ms_between(restart_ns, monotonic_ns()),
                   "the restarted plant node published again");
        }
      }
      if (plant_running) drive_episodes();
      if (s_.invalid_policy.enabled && !invalid_sent && t >= s_.invalid_policy.at_s) {
        invalid_sent = true;
        publish_invalid_policy();
      }
      if (s_.shadow.enabled && shadow_sent_ns_ == 0 && t >= s_.shadow.at_s) publish_shadow();
      if (shadow_gate_ && shadow_gate_->verdict() == dds::ShadowGate::Verdict::kWaiting) step_shadow();
      report_progress(now);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  // Every progress_every_s of wall time once observations flow: where the run is and
  // how long it has left at the rate since the first observation.
  void report_progress(std::int64_t now) {
    if (!o_.progress || o_.progress_every_s <= 0) return;
    const std::int64_t t0 = first_obs_ns_.load();
    if (t0 == 0) return;
    const auto every_ns = static_cast<std::int64_t>(o_.progress_every_s * 1e9);
    if (next_progress_ns_ == 0) next_progress_ns_ = t0 + every_ns;
    if (now < next_progress_ns_) return;
    next_progress_ns_ = now + every_ns;
    RunProgress p;
    p.total_steps = s_.steps * s_.episodes;
    p.step = std::min(steps_seen_.load(), p.total_steps);
    p.episodes = s_.episodes;
    p.episode = s_.steps == 0 ? 0 : std::min(p.step / s_.steps, s_.episodes - 1);
    p.elapsed_s = static_cast<double>(now - t_start_) / 1e9;
    const double stepping_s = static_cast<double>(now - t0) / 1e9;
    if (p.step > 0 && stepping_s > 0) {
      p.left_s = static_cast<double>(p.total_steps - p.step) * stepping_s / static_cast<double>(p.step);
      if (s_.duration_s > 0) p.left_s = std::min(p.left_s, std::max(0.0, s_.duration_s - stepping_s));
    }
    o_.progress(p);
  }

  // [shadow]: the candidate, read before anything starts so that a bad file stops the
  // run at once. Without a file, the scenario policy's rules as the next version.
  void load_shadow_candidate() {
    if (s_.shadow.policy_path.empty()) {
      shadow_policy_ = policy_;
      shadow_policy_.version = policy_.version + 1;
      shadow_policy_.provenance_json = R"({"scenario":"shadow","rules":"the scenario policy's"})";
      return;
    }
    try {
      shadow_policy_ = policy::read_policy_file(s_.shadow.policy_path);
    } catch (const std::exception& e) {
      throw ScenarioError(s_.source + ": shadow.policy: " + e.what());
    }
    if (shadow_policy_.plant != s_.plant.name || shadow_policy_.version <= policy_.version) {
      throw ScenarioError(s_.source + ": shadow.policy: '" + s_.shadow.policy_path + "' must be a " + s_.plant.name +
                          " policy with a version above the scenario policy's " + std::to_string(policy_.version));
    }
  }

  void publish_shadow() {
    msg::Policy m = dds::to_msg(shadow_policy_);
    m.shadow(true);
    shadow_sent_ns_ = monotonic_ns();
    shadow_gate_.emplace(shadow_policy_.version, *policy::find_plant_spec(s_.plant.name), s_.shadow.criteria, 0.0);
    shadow_writer_->write(m);
    event("publish", "shadow", "version " + std::to_string(shadow_policy_.version) + " as a shadow candidate");
  }

  // One look at the newest status; on the verdict, promote (or not) and report.
  void step_shadow() {
    const double t = static_cast<double>(monotonic_ns() - shadow_sent_ns_) / 1e9;
    const auto st = status_.latest();
    if (st) {
      shadow_gate_->observe(*st, t);
    } else {
      shadow_gate_->tick(t);
    }
    const auto verdict = shadow_gate_->verdict();
    if (verdict == dds::ShadowGate::Verdict::kWaiting) return;
    reaction("shadow", dds::verdict_name(verdict), ms_between(shadow_sent_ns_, monotonic_ns()),
             shadow_gate_->reason());
    if (verdict == dds::ShadowGate::Verdict::kPassed && s_.shadow.promote) {
      promote_sent_ns_ = monotonic_ns();
      policy_writer_->write(dds::to_msg(shadow_policy_));
      event("publish", "shadow", "version " + std::to_string(shadow_policy_.version) + " promoted to active");
    }
  }

  // After the run: what the shadow showed, and from the plant's recording whether its
  // version acted before the promotion (it must not: that is the harness's check).
  void report_shadow() {
    if (!s_.shadow.enabled) return;
    nlohmann::json r{{"version", shadow_policy_.version}, {"promote", s_.shadow.promote},
                     {"published", shadow_sent_ns_ != 0}, {"promoted", promote_sent_ns_ != 0}};
    if (shadow_gate_) {
      const auto& f = shadow_gate_->figures();
      r["verdict"] = dds::verdict_name(shadow_gate_->verdict());
      r["reason"] = shadow_gate_->reason();
      r["figures"] = {{"cycles", f.cycles}, {"seconds", f.seconds}, {"nonfinite", f.nonfinite},
                      {"diff_mean", f.diff_mean}, {"diff_p99", f.diff_p99}, {"diff_max", f.diff_max},
                      {"limit_share", f.limit_share}, {"exec_p99_us", f.exec_p99_us}};
    }
    if (promote_sent_ns_ != 0) r["promoted_ms"] = ms_between(t_start_, promote_sent_ns_);
    std::uint64_t acts = 0, acts_before = 0, acts_total = 0;
    for (const auto& tag : plant_tags_) {
      std::ifstream in(dir_ + "/" + recording_name(tag));
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        if (line.rfind("act,", 0) != 0) continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string item;
        for (int i = 0; i < 10 && std::getline(ss, item, ','); ++i) f.push_back(item);
        if (f.size() < 10) continue;
        ++acts_total;
        if (std::stoull(f[9]) != shadow_policy_.version) continue;
        ++acts;
        // An action arrives after the controller computed it, so one computed after the
        // promotion was sent has a later stamp than the send.
        if (promote_sent_ns_ == 0 || std::stoll(f[5]) < promote_sent_ns_) ++acts_before;
      }
    }
    r["plant_actions"] = acts_total;
    r["plant_actions_of_shadow_version"] = acts;
    r["plant_actions_of_shadow_version_before_promotion"] = acts_before;
    r["never_acted_in_shadow"] = acts_before == 0;
    if (acts_before > 0) {
      report_["ok"] = false;
      report_["error"] = "the shadow version " + std::to_string(shadow_policy_.version) + " reached the plant " +
                         std::to_string(acts_before) + " times before its promotion";
    }
    report_["shadow"] = r;
  }

  // A separate, short-lived writer: once the rejection is seen it is deleted, so the
  // transient-local topic keeps offering the good policy to a restarted controller.
  void publish_invalid_policy() {
    const auto bad = make_invalid_policy(policy_, s_.invalid_policy.kind);
    const std::uint64_t rejections_before = status_.latest() ? status_.latest()->rejections() : 0;
    const std::int64_t sent_ns = monotonic_ns();
    {
      dds::DdsNode temp(o_.domain, "fuzzyrl-hil-bad-policy", dds::Role::kHarness);
      auto& w = temp.make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
      dds::wait_for([&] { return w.matched() > 0; }, std::chrono::duration<double>(s_.discovery_timeout_s));
      w.write(dds::to_msg(bad));
      event("publish", "invalid_policy", s_.invalid_policy.kind + ", version " + std::to_string(bad.version));
      std::string reason;
      const bool rejected = dds::wait_for(
          [&] {
            auto st = status_.latest();
            if (st && st->rejections() > rejections_before) {
              reason = st->last_rejection_reason();
              return true;
            }
            return false;
          },
          std::chrono::duration<double>(s_.discovery_timeout_s));
      auto st = status_.latest();
      const bool kept = st && st->active_version() == policy_.version;
      if (rejected) {
        reaction("invalid_policy", kept ? "rejected" : "rejected_but_active_changed", ms_between(sent_ns, monotonic_ns()),
                 reason);
        report_["invalid_policy"] = {{"kind", s_.invalid_policy.kind}, {"version", bad.version},
                                     {"rejected", true}, {"reason", reason}, {"active_version_kept", kept}};
      } else {
        report_["invalid_policy"] = {{"kind", s_.invalid_policy.kind}, {"version", bad.version},
                                     {"rejected", false}, {"active_version_kept", kept},
                                     {"active_version", st ? st->active_version() : 0}};
      }
      // Give the reliable writer time to hand the sample over before it goes away.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  void shutdown() {
    if (plant_.started() && plant_.running()) {
      plant_.stop();
      event("stop", plant_tag_, "");
    }
    if (controller_.started() && controller_.running()) {
      // The last status before stopping carries the run's controller figures.
      std::this_thread::sleep_for(std::chrono::milliseconds(150));
      const int code = controller_.stop();
      event("stop", "controller", "exit " + std::to_string(code));
    }
    dds_.reset();
  }

  void event(const std::string& what, const std::string& who, const std::string& detail) {
    events_.push_back({{"t_ms", run_ms()}, {"event", what}, {"process", who}, {"detail", detail}});
  }
  void reaction(const std::string& fault, const std::string& what, double after_ms, const std::string& detail) {
    reactions_.push_back({{"fault", fault}, {"reaction", what}, {"after_ms", after_ms}, {"detail", detail}});
  }
  double run_ms() const { return ms_between(t_start_, monotonic_ns()); }

  void build_report() {
    nlohmann::json plants = nlohmann::json::array();
    nlohmann::json episodes = nlohmann::json::array();
    nlohmann::json injected = nlohmann::json::object();
    for (const auto& tag : plant_tags_) {
      std::ifstream in(dir_ + "/" + tag + ".json");
      nlohmann::json j;
      try {
        in >> j;
      } catch (const std::exception&) {
        plants.push_back({{"process", tag}, {"summary", nullptr}, {"note", "no summary (killed or failed)"}});
        continue;
      }
      const std::string why = j.value("stop_reason", std::string());
      if (error_.empty() && (why == "no_command" || why == "no_action" || why == "no_policy" || why == "no_controller")) {
        error_ = tag + " stopped: " + why + ": " + j.value("message", std::string());
        report_["ok"] = false;
        report_["error"] = error_;
      }
      for (auto& e : j["episodes"]) {
        e["process"] = tag;
        episodes.push_back(e);
      }
      for (auto& [k, v] : j["faults"].items()) injected[k] = injected.value(k, 0ULL) + v.get<std::uint64_t>();
      plants.push_back({{"process", tag}, {"summary", j}});
    }
    report_["episode_start"] = s_.episodes_on_command ? "command" : "plant";
    report_["reset_commands_sent"] = next_command_;
    report_["reset_commands_repeated"] = commands_repeated_;
    if (s_.compare_lockstep && error_.empty()) add_lockstep_comparison(episodes);
    report_["episodes"] = episodes;
    double ret = 0, pen = 0, succ = 0;
    for (const auto& e : episodes) {
      ret += e["return"].get<double>();
      pen += e["penalty"].get<double>();
      succ += e["success"].get<bool>() ? 1 : 0;
    }
    const double n = episodes.empty() ? 1.0 : static_cast<double>(episodes.size());
    report_["return_mean"] = ret / n;
    report_["penalty_mean"] = pen / n;
    report_["success_rate"] = plants::plant_info(s_.plant.name).has_goal ? nlohmann::json(succ / n) : nlohmann::json(nullptr);
    report_["plant_nodes"] = plants;
    if (!plants.empty() && plants[0].contains("summary") && !plants[0]["summary"].is_null()) {
      const auto& p = plants.back()["summary"].is_null() ? plants[0]["summary"] : plants.back()["summary"];
      report_["e2e_us"] = p["e2e_us"];
      report_["plant_lateness_us"] = p["late_us"];
      report_["plant_deadline_misses"] = p["deadline_misses"];
      report_["stale_steps"] = p["stale_steps"];
    }
    // Start-up figures of the first plant process, from its own summary.
    if (!plants.empty() && !plants[0]["summary"].is_null()) {
      const auto& p = plants[0]["summary"];
      // Process start (fork) to the node's main, to matched, to the first action.
      const double to_main = ms_between(first_plant_spawn_ns_, p["start_ns"].get<std::int64_t>());
      startup_["plant_spawn_to_main_ms"] = to_main;
      if (!p["matched_ms"].is_null()) startup_["plant_spawn_to_matched_ms"] = to_main + p["matched_ms"].get<double>();
      if (!p["first_action_ms"].is_null()) {
        startup_["plant_spawn_to_first_action_ms"] = to_main + p["first_action_ms"].get<double>();
      }
    }
    report_["startup"] = startup_;
    nlohmann::json timeline = nlohmann::json::array();
    nlohmann::json last = nullptr;
    {
      std::lock_guard lock(status_.mutex);
      std::string prev;
      for (const auto& [t, st] : status_.samples) {
        std::ostringstream key;
        key << controller_state_name(st.state()) << st.active_version() << "/" << st.rejections() << "/" << st.shadow_version();
        if (key.str() != prev) {
          timeline.push_back({{"t_ms", ms_between(t_start_, t)}, {"state", controller_state_name(st.state())},
                              {"active_version", st.active_version()}, {"rejections", st.rejections()},
                              {"shadow_version", st.shadow_version()}});
          prev = key.str();
        }
      }
      if (!status_.samples.empty()) {
        last = controller_status_json(status_.samples.back().second);
      }
    }
    report_["controller"] = {{"last_status", last}, {"timeline", timeline}, {"status_samples", status_.size()}};
    report_["faults"] = {{"injected", injected}, {"events", events_}};
    // Sample faults: reactions from the recorded actions; accounting of every sample.
    nlohmann::json recordings = nlohmann::json::array();
    for (const auto& tag : plant_tags_) {
      const std::string path = dir_ + "/" + recording_name(tag);
      if (!fs::exists(path)) continue;
      auto a = analyse_recording(path, 1.0 / s_.controller_rate_hz, s_.watchdog_periods);
      a["file"] = recording_name(tag);
      for (auto& [kind, r] : a["sample_faults"].items()) {
        if (r.contains("hold_after_ms")) {
          reactions_.push_back({{"fault", kind}, {"reaction", "HOLD"}, {"after_ms", r["hold_after_ms"]},
                                {"after_periods", r["hold_after_periods"]},
                                {"recovered_after_ms", r.value("recovered_after_ms", nlohmann::json(nullptr))},
                                {"process", tag}});
        }
      }
      recordings.push_back(a);
    }
    report_["recordings"] = recordings;
    report_["reactions"] = reactions_;
    // Accounting for the first (unkilled or killed) plant node that left a summary.
    nlohmann::json accounting = nlohmann::json::array();
    for (std::size_t i = 0; i < plant_tags_.size() && i < recordings.size(); ++i) {
      const auto& rows = recordings[i]["rows"];
      const auto& p = plants[i]["summary"];
      nlohmann::json acc{{"process", plant_tags_[i]}, {"recorded_obs", rows["obs"]}, {"recorded_drops", rows["drop"]}};
      if (!p.is_null()) {
        const auto released = p["faults"]["released"].get<std::uint64_t>();
        const auto dropped = p["faults"]["dropped"].get<std::uint64_t>();
        acc["released"] = released;
        acc["dropped"] = dropped;
        acc["lost"] = (released - std::min(released, rows["obs"].get<std::uint64_t>())) +
                      (dropped - std::min(dropped, rows["drop"].get<std::uint64_t>()));
      }
      accounting.push_back(acc);
    }
    report_["accounting"] = accounting;
    report_["monitor_observations"] = monitored_.load();
    if (s_.verify_lockstep && error_.empty()) verify_lockstep();
    report_shadow();
    VerdictOptions verdict;
    verdict.plant_period_s = s_.period_s > 0 ? s_.period_s : control_period_s_;
    verdict.require_goal = o_.require_goal;
    add_verdicts(report_, s_, verdict);
  }

  RolloutSpec reference_spec() const {
    RolloutSpec spec;
    spec.plant = s_.plant;
    spec.seed = s_.seed;
    spec.start_states = s_.start_states;
    spec.steps = s_.steps;
    spec.episodes = s_.episodes;
    if (!s_.start_from.empty()) spec.start_states.push_back(start_from_state(*make_hil_plant(s_.plant)));
    return spec;
  }

  // compare_lockstep: each episode's lockstep figures beside the run's own. They come
  // from the in-process rollout, which lockstep over DDS reproduces bit for bit (the
  // lockstep tests check that), with the plant node's rules for penalty and success.
  void add_lockstep_comparison(nlohmann::json& episodes) {
    const auto steps = reference_rollout(reference_spec(), policy_);
    std::map<std::uint64_t, plants::EpisodeFigures> by_episode;
    for (const auto& st : steps) by_episode[st.episode].add(st.reward);
    const bool has_success = plants::plant_info(s_.plant.name).has_goal;
    double pen = 0, ret = 0, succ = 0;
    for (auto& e : episodes) {
      const auto it = by_episode.find(e["episode"].get<std::uint64_t>());
      if (it == by_episode.end()) continue;
      const auto& f = it->second;
      const bool success = has_success && f.held_goal(s_.steps);
      e["lockstep"] = {{"return", f.ret}, {"penalty", f.penalty_steps}, {"success", success}};
      pen += static_cast<double>(f.penalty_steps);
      ret += f.ret;
      succ += success ? 1 : 0;
    }
    const double n = by_episode.empty() ? 1.0 : static_cast<double>(by_episode.size());
    report_["lockstep_comparison"] = {
        {"source", "in-process rollout (equal to lockstep over DDS bit for bit)"},
        {"penalty_mean", pen / n},
        {"return_mean", ret / n},
        {"success_rate", has_success ? nlohmann::json(succ / n) : nlohmann::json(nullptr)}};
  }

  void verify_lockstep() {
    auto plant = make_hil_plant(s_.plant);
    const auto expected = reference_rollout(reference_spec(), policy_);
    const auto recorded = read_recorded_steps(dir_ + "/recording.csv", plant->observation_names().size(),
                                              plant->action_names().size());
    const auto c = compare_steps(expected, recorded);
    report_["lockstep_check"] = {{"steps_compared", c.compared}, {"expected_steps", expected.size()},
                                 {"identical", c.identical}, {"max_abs_diff", c.max_abs_diff},
                                 {"first_difference", c.first_difference}};
  }

  void write_report() {
    std::ofstream out(dir_ + "/report.json");
    out << report_.dump(2) << "\n";
  }

  void make_plots() {
    const std::string script = std::string(FUZZYRL_HIL_SOURCE_DIR) + "/tools/plots/hil_plots.py";
    if (!fs::exists(script) || !fs::exists("/usr/bin/python3")) {
      report_["plots_error"] = "plot script or /usr/bin/python3 missing";
      return;
    }
    ChildProcess py;
    py.start({"/usr/bin/python3", script, dir_}, dir_ + "/plots.out", dir_ + "/plots.log");
    const auto code = py.wait_for(std::chrono::seconds(60));
    if (!code || *code != 0) {
      if (!code) py.kill_now();
      report_["plots_error"] = "plot script failed: " + tail_of(dir_ + "/plots.log", 300);
      return;
    }
    nlohmann::json files = nlohmann::json::array();
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().extension() == ".png") files.push_back(e.path().filename().string());
    }
    report_["plots"] = files;
  }

  const Scenario& s_;
  RunOptions o_;
  std::string dir_;
  policy::Policy policy_;
  nlohmann::json report_ = nlohmann::json::object();
  nlohmann::json startup_ = nlohmann::json::object();
  nlohmann::json events_ = nlohmann::json::array();
  nlohmann::json reactions_ = nlohmann::json::array();
  std::string error_;
  std::int64_t t_start_ = monotonic_ns();
  std::int64_t first_plant_spawn_ns_ = 0;

  policy::Policy shadow_policy_;
  std::optional<dds::ShadowGate> shadow_gate_;
  std::int64_t shadow_sent_ns_ = 0;
  std::int64_t promote_sent_ns_ = 0;

  StatusLog status_;
  std::size_t status_seen_before_ = 0;
  std::atomic<std::int64_t> first_obs_ns_{0};
  std::atomic<std::uint64_t> monitored_{0};
  std::atomic<std::uint64_t> episodes_done_{0};
  std::atomic<std::uint64_t> episodes_started_{0};
  std::atomic<std::uint64_t> steps_seen_{0};  // over all episodes of the current plant process
  std::int64_t next_progress_ns_ = 0;
  std::uint64_t next_command_ = 0;
  std::uint64_t commands_repeated_ = 0;
  std::int64_t last_command_ns_ = 0;
  double control_period_s_ = 0.02;
  std::vector<std::vector<double>> command_states_;
  ChildProcess controller_;
  ChildProcess plant_;
  std::string controller_log_;
  std::string plant_tag_;
  std::vector<std::string> plant_tags_;
  std::unique_ptr<dds::DdsNode> dds_;  // last: destroyed first, before the state its callbacks touch
  dds::Writer<msg::Policy>* policy_writer_ = nullptr;
  dds::Writer<msg::Policy>* shadow_writer_ = nullptr;
  dds::Writer<msg::PlantCommand>* command_writer_ = nullptr;
  dds::Reader<msg::Observation>* monitor_ = nullptr;
};

}  // namespace

nlohmann::json run_scenario(const Scenario& scenario, const RunOptions& options) {
  Runner runner(scenario, options);
  return runner.run();
}

nlohmann::json analyse_recording(const std::string& path, double controller_period_s, int watchdog_periods) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read recording '" + path + "'");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::uint64_t> rows{{"obs", 0}, {"obs_copies", 0}, {"drop", 0}, {"act", 0}, {"step", 0},
                                            {"reset", 0}, {"stale_steps", 0}, {"hold_actions", 0}};
  struct Span {
    std::uint64_t samples = 0;
    std::int64_t first = 0, last = 0;
  };
  std::map<std::string, Span> faults;
  std::vector<std::pair<std::int64_t, bool>> acts;  // stamp, hold
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    for (int i = 0; i < 11 && std::getline(ss, item, ','); ++i) f.push_back(item);
    if (f.size() < 11) continue;
    const std::string& kind = f[0];
    const std::int64_t stamp = std::stoll(f[5]);
    if (kind == "obs" && f[7] == "1") {
      ++rows["obs_copies"];
    }
    if (rows.contains(kind)) ++rows[kind];
    if (kind == "step" && f[6] == "stale_action") ++rows["stale_steps"];
    if (kind == "act") {
      const bool hold = f[10] == "1";
      if (hold) ++rows["hold_actions"];
      acts.emplace_back(stamp, hold);
    }
    if ((kind == "obs" && f[7] == "0") || kind == "drop") {
      std::stringstream ev(f[6]);
      std::string e;
      while (std::getline(ev, e, '|')) {
        if (e.empty()) continue;
        auto& sp = faults[e];
        if (sp.samples++ == 0) sp.first = stamp;
        sp.last = stamp;
      }
    }
  }
  nlohmann::json sample_faults = nlohmann::json::object();
  for (const auto& [kind, sp] : faults) {
    nlohmann::json r{{"samples", sp.samples}, {"first_ms_into_file", nullptr}};
    r.erase("first_ms_into_file");
    // The first HOLD action after the fault began, and the first RUNNING one after
    // both that and the last faulted sample.
    std::int64_t hold_ns = 0;
    for (const auto& [t, hold] : acts) {
      if (hold && t >= sp.first) {
        hold_ns = t;
        break;
      }
    }
    if (hold_ns != 0) {
      r["hold_after_ms"] = ms_between(sp.first, hold_ns);
      r["hold_after_periods"] = static_cast<double>(hold_ns - sp.first) / 1e9 / controller_period_s;
      r["watchdog_periods"] = watchdog_periods;
      for (const auto& [t, hold] : acts) {
        if (!hold && t > hold_ns && t > sp.last) {
          r["recovered_after_ms"] = ms_between(sp.last, t);
          break;
        }
      }
    }
    sample_faults[kind] = r;
  }
  return {{"rows", rows}, {"sample_faults", sample_faults}};
}

}  // namespace fuzzyrl::hil
