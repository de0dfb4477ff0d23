// fuzzyrl bench soak: the controller and a plant node as real processes, and a
// publisher in this process that hot-swaps a new policy version every 100 ms for
// --minutes; every tenth version is invalid on purpose. It reports
//  - the resident set (VmRSS) of every process, sampled every second: after the
//    warm-up it must stay within 1 MiB of where the warm-up left it;
//  - every published version: acknowledged live (an action computed by it, or the
//    controller's status naming it active) or rejected with a reason (the status's
//    last_rejected_version / last_rejection_reason); none lost, no invalid one live;
//  - the controller's deadline misses per second (its status), beside the bare timer
//    loop's in this process, measured before and after the soak in the same run.
// A run folder (--run-dir, default <runs root>/soak-<UTC stamp>, tools/cli/runs.hpp) keeps the children's logs
// and rss.csv; tools/plots/soak_rss.py draws rss.png from it.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "idl/dds_endpoints.hpp"
#include "idl/dds_participant.hpp"
#include "idl/topics.hpp"
#include "idl/policy_msg.hpp"
#include "rt_controller/controller/rt_thread.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "tools/cli/child_process.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/runs.hpp"

namespace fuzzyrl::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
namespace ctl = fuzzyrl::controller;

struct Options {
  double minutes = 10.0;
  double swap_ms = 100.0;
  int invalid_every = 10;
  double rate_hz = 1000.0;
  double warmup_s = 60.0;
  double bare_s = 10.0;
  int domain = -1;
  std::string run_dir;
  bool json = false;
};

// VmRSS of a process in KiB; -1 when it is gone.
long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}


// The bare timer loop at the controller's rate for `seconds`: its misses per second.
double bare_loop_misses_per_s(double rate_hz, double seconds) {
  ctl::PeriodicLoop loop(static_cast<std::int64_t>(1e9 / rate_hz));
  std::atomic<bool> stop{false};
  ctl::CycleTiming timing;
  loop.run(stop, [&](std::int64_t, std::int64_t) { while (loop.pop_timing(timing)) {} },
           static_cast<std::uint64_t>(rate_hz * seconds));
  return static_cast<double>(loop.misses()) / seconds;
}

// Version v's policy: a random valid cart-pole policy, or (every `invalid_every`-th)
// one that reads an input the plant does not have.
msg::Policy version_message(std::uint64_t v, bool invalid) {
  policy::RandomPolicyOptions ro;
  ro.version = v;
  policy::Policy p = policy::random_policy(policy::cartpole_spec(), v, ro);
  msg::Policy m = dds::to_msg(p);
  if (invalid) m.rule_bases()[0].rules()[0].dimensions()[0].input("omega");
  return m;
}

struct Series {
  std::string name;
  pid_t pid = -1;
  std::vector<long> rss;  // KiB, one per sample
};

json rss_summary(const Series& s, std::size_t warmup_samples) {
  json j{{"pid", s.pid}, {"samples", s.rss.size()}};
  if (s.rss.size() <= warmup_samples) {
    j["flat"] = nullptr;
    return j;
  }
  const long at_warmup = s.rss[warmup_samples];
  long lo = at_warmup, hi = at_warmup;
  for (std::size_t i = warmup_samples; i < s.rss.size(); ++i) {
    if (s.rss[i] < 0) continue;
    lo = std::min(lo, s.rss[i]);
    hi = std::max(hi, s.rss[i]);
  }
  j["start_kib"] = s.rss.front();
  j["after_warmup_kib"] = at_warmup;
  j["min_after_warmup_kib"] = lo;
  j["max_after_warmup_kib"] = hi;
  j["end_kib"] = s.rss.back();
  j["growth_kib"] = hi - at_warmup;
  j["flat"] = hi - at_warmup <= 1024 && at_warmup - lo <= 1024;
  return j;
}

void run(const Options& o) {
  if (!(o.minutes > 0)) throw UserError("--minutes: must be > 0");
  if (!(o.swap_ms >= 10)) throw UserError("--swap-ms: must be at least 10");
  if (o.invalid_every < 0) throw UserError("--invalid-every: must be >= 0 (0: every version valid)");
  const double soak_s = o.minutes * 60.0;
  const double warmup_s = std::min(o.warmup_s, soak_s / 2);
  const int domain = o.domain >= 0 ? o.domain : dds::domain_from_env();
  const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
  const fs::path controller_exe = bin / "fuzzyrl-controller";
  if (!fs::exists(controller_exe)) throw UserError("controller executable not found: " + controller_exe.string());
  const fs::path config = fs::path(FUZZYRL_SOURCE_DIR) / "config" / "controller" / "cartpole.toml";
  const fs::path run_dir = o.run_dir.empty() ? default_run_dir("soak", "") : fs::path(o.run_dir);
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw UserError("--run-dir: cannot create " + run_dir.string() + ": " + ec.message());
  auto say = [&](const std::string& line) { std::fprintf(stderr, "bench soak: %s\n", line.c_str()); };

  say("bare timer loop, " + std::to_string(static_cast<int>(o.bare_s)) + " s (before)");
  const double bare_before = bare_loop_misses_per_s(o.rate_hz, o.bare_s);

  const std::string dom = std::to_string(domain);
  const int bound_s = static_cast<int>(soak_s + 60);
  std::vector<Child> children;
  children.push_back(spawn("bench soak", "controller",
                           {controller_exe.string(), "--config", config.string(), "--domain", dom, "--seconds",
                            std::to_string(bound_s)},
                           run_dir / "controller.out", run_dir / "controller.log"));
  children.push_back(spawn("bench soak", "plant",
                           {(bin / "fuzzyrl").string(), "plant", "run", "--plant", "cartpole", "--mode", "realtime",
                            "--steps", "200", "--episodes", "1000000", "--duration", std::to_string(bound_s - 10),
                            "--domain", dom, "--discovery-timeout", "30", "--json"},
                           run_dir / "plant.json", run_dir / "plant.log"));
  auto stop_children = [&] {
    for (auto& c : children) c.stop(5.0);
  };

  std::mutex mutex;
  std::set<std::uint64_t> live;                      // versions seen computing actions or active
  std::map<std::uint64_t, std::string> rejected;     // version -> reason
  msg::ControllerStatus last_status;
  bool have_status = false;
  dds::DdsNode node(domain, "fuzzyrl-bench-soak", dds::Role::kBench);
  auto& policy_writer = node.make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
  node.make_reader<msg::ControllerStatus>(dds::kControllerStatusTopic, dds::qos::kStatusReader,
                                          [&](const msg::ControllerStatus& s) {
                                            std::lock_guard lock(mutex);
                                            last_status = s;
                                            have_status = true;
                                            if (s.active_version() != 0) live.insert(s.active_version());
                                            if (s.last_rejected_version() != 0) {
                                              rejected.emplace(s.last_rejected_version(), s.last_rejection_reason());
                                            }
                                          });
  node.make_reader<msg::Action>(dds::action_topic("cartpole"), dds::qos::kActionReader,
                                [&](const msg::Action& a) {
                                  if (a.hold() || a.policy_version() == 0) return;
                                  std::lock_guard lock(mutex);
                                  live.insert(a.policy_version());
                                });
  const bool up = dds::wait_for(
      [&] {
        std::lock_guard lock(mutex);
        return have_status && policy_writer.matched() > 0;
      },
      std::chrono::seconds(30));
  if (!up) {
    stop_children();
    throw std::runtime_error("bench soak: the controller did not come up within 30 s (see " +
                             (run_dir / "controller.log").string() + ")");
  }

  std::vector<Series> series{{"controller", children[0].pid(), {}}, {"plant", children[1].pid(), {}},
                             {"publisher", getpid(), {}}};
  std::ofstream rss_csv(run_dir / "rss.csv");
  rss_csv << "seconds,controller_kib,plant_kib,publisher_kib,controller_misses,controller_cycles\n";
  std::vector<json> per_minute;
  std::vector<std::uint64_t> published_valid, published_invalid;
  std::uint64_t version = 1;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto next_swap = t0;
  auto next_sample = t0;
  std::uint64_t misses_at_minute = 0, cycles_at_minute = 0, misses_at_warmup = 0;
  std::uint64_t misses_start = 0, cycles_start = 0;
  {
    std::lock_guard lock(mutex);
    misses_start = misses_at_minute = last_status.deadline_misses();
    cycles_start = cycles_at_minute = last_status.cycles();
  }
  double next_minute = 60.0;
  bool warm = false;
  say("soaking " + std::to_string(o.minutes) + " min: a new version every " + std::to_string(static_cast<int>(o.swap_ms)) +
      " ms, domain " + dom + ", run folder " + run_dir.string());
  while (elapsed() < soak_s) {
    const auto now = Clock::now();
    if (now >= next_swap) {
      ++version;
      const bool invalid = o.invalid_every > 0 && version % static_cast<std::uint64_t>(o.invalid_every) == 0;
      policy_writer.write(version_message(version, invalid));
      (invalid ? published_invalid : published_valid).push_back(version);
      next_swap += std::chrono::microseconds(static_cast<std::int64_t>(o.swap_ms * 1000));
    }
    if (now >= next_sample) {
      next_sample += std::chrono::seconds(1);
      msg::ControllerStatus st;
      {
        std::lock_guard lock(mutex);
        st = last_status;
      }
      rss_csv << elapsed();
      for (auto& s : series) {
        s.rss.push_back(rss_kib(s.pid));
        rss_csv << ',' << s.rss.back();
      }
      rss_csv << ',' << st.deadline_misses() << ',' << st.cycles() << '\n';
      if (!warm && elapsed() >= warmup_s) {
        warm = true;
        misses_at_warmup = st.deadline_misses();
      }
      if (elapsed() >= next_minute) {
        per_minute.push_back({{"minute", per_minute.size() + 1},
                              {"misses_per_s", static_cast<double>(st.deadline_misses() - misses_at_minute) / 60.0},
                              {"cycles", st.cycles() - cycles_at_minute}});
        misses_at_minute = st.deadline_misses();
        cycles_at_minute = st.cycles();
        next_minute += 60.0;
        say("minute " + std::to_string(per_minute.size()) + ": " + std::to_string(version - 1) + " versions published, "
            "controller RSS " + std::to_string(series[0].rss.back()) + " KiB, " +
            std::to_string(per_minute.back()["misses_per_s"].get<double>()) + " misses/s");
      }
      for (auto& c : children) {
        if (!c.alive()) {
          stop_children();
          throw std::runtime_error("bench soak: the " + c.name + " process ended during the soak (exit " +
                                   std::to_string(c.exit_code()) + "), see " + run_dir.string());
        }
      }
    }
    std::this_thread::sleep_until(std::min(next_swap, next_sample));
  }
  // The last versions' acknowledgements.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  msg::ControllerStatus final_status;
  std::set<std::uint64_t> live_seen;
  std::map<std::uint64_t, std::string> rejected_seen;
  {
    std::lock_guard lock(mutex);
    final_status = last_status;
    live_seen = live;
    rejected_seen = rejected;
  }
  const double soak_seconds = elapsed();
  rss_csv.close();  // complete before the plot reads it
  stop_children();

  say("bare timer loop, " + std::to_string(static_cast<int>(o.bare_s)) + " s (after)");
  const double bare_after = bare_loop_misses_per_s(o.rate_hz, o.bare_s);

  std::vector<std::uint64_t> lost, invalid_live, rejected_valid;
  for (std::uint64_t v : published_valid) {
    if (!live_seen.count(v)) (rejected_seen.count(v) ? rejected_valid : lost).push_back(v);
  }
  std::uint64_t invalid_named = 0;
  for (std::uint64_t v : published_invalid) {
    if (live_seen.count(v)) invalid_live.push_back(v);
    if (rejected_seen.count(v)) ++invalid_named;
    else if (!live_seen.count(v)) lost.push_back(v);
  }
  std::sort(lost.begin(), lost.end());
  const auto warmup_samples = static_cast<std::size_t>(warmup_s);
  json processes = json::object();
  bool all_flat = true;
  for (const auto& s : series) {
    processes[s.name] = rss_summary(s, warmup_samples);
    all_flat = all_flat && processes[s.name]["flat"] == true;
  }
  const double after_warmup_s = soak_seconds - warmup_s;
  const double misses_per_s =
      after_warmup_s > 0 ? static_cast<double>(final_status.deadline_misses() - misses_at_warmup) / after_warmup_s : 0.0;
  std::string reasons_sample;
  for (const auto& [v, r] : rejected_seen) {
    reasons_sample = "v" + std::to_string(v) + ": " + r;
    break;
  }
  const json j{
      {"minutes", o.minutes},
      {"seconds", soak_seconds},
      {"warmup_s", warmup_s},
      {"swap_ms", o.swap_ms},
      {"rate_hz", o.rate_hz},
      {"domain", domain},
      {"run_dir", run_dir.string()},
      {"versions", {{"published", published_valid.size() + published_invalid.size()},
                    {"published_valid", published_valid.size()},
                    {"published_invalid", published_invalid.size()},
                    {"live", published_valid.size() - lost.size() - rejected_valid.size()},
                    {"rejected_with_reason", invalid_named + rejected_valid.size()},
                    {"controller_rejections", final_status.rejections()},
                    {"valid_rejected", rejected_valid},
                    {"invalid_live", invalid_live},
                    {"lost", lost},
                    {"a_rejection_reason", reasons_sample},
                    {"last_active_version", final_status.active_version()}}},
      {"rss", processes},
      {"controller", {{"cycles", final_status.cycles() - cycles_start},
                      {"deadline_misses", final_status.deadline_misses() - misses_start},
                      {"misses_per_s_after_warmup", misses_per_s},
                      {"per_minute", per_minute},
                      {"lateness_p99_us", final_status.lateness_p99_us()},
                      {"exec_p99_us", final_status.exec_p99_us()},
                      {"actions_dropped", final_status.actions_dropped()}}},
      {"bare_loop_misses_per_s", {{"before", bare_before}, {"after", bare_after}}},
      {"verdict", {{"rss_flat_within_1_mib", all_flat},
                   {"none_lost", lost.empty()},
                   {"no_invalid_version_live", invalid_live.empty()},
                   {"every_version_acknowledged", lost.empty() && rejected_valid.empty() && invalid_live.empty()}}}};
  {
    std::ofstream(run_dir / "soak.json") << j.dump(1) << "\n";
  }
  // The plot (rss.png) beside the figures; a missing matplotlib costs the plot only.
  const fs::path script = fs::path(FUZZYRL_SOURCE_DIR) / "tools" / "plots" / "soak_rss.py";
  const std::string plot_cmd = "/usr/bin/python3 " + script.string() + " " + run_dir.string() + " >" +
                               (run_dir / "plot.log").string() + " 2>&1";
  if (std::system(plot_cmd.c_str()) != 0) say("the plot failed, see " + (run_dir / "plot.log").string());
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("soak %.1f min: %zu versions (%zu invalid): %zu lost, %zu invalid live; RSS flat within 1 MiB: %s; "
                "controller %.3f misses/s (bare loop %.3f before, %.3f after) -> %s\n",
                o.minutes, published_valid.size() + published_invalid.size(), published_invalid.size(), lost.size(),
                invalid_live.size(), all_flat ? "yes" : "NO", misses_per_s, bare_before, bare_after,
                (run_dir / "soak.json").c_str());
  }
  if (!lost.empty() || !invalid_live.empty() || !all_flat) set_exit_code(1);
}

const Registrar kRegistrar{"bench soak", [](CLI::App& app) {
  CLI::App* bench = bench_group(app);
  auto* cmd = bench->add_subcommand(
      "soak", "Controller and plant node as processes, a policy swap every 100 ms for --minutes: RSS, versions, misses");
  auto o = std::make_shared<Options>();
  cmd->add_option("--minutes", o->minutes, "length of the soak (default 10)")->check(CLI::Range(0.05, 10000.0));
  cmd->add_option("--swap-ms", o->swap_ms, "a new policy version every this many ms (default 100)")
      ->check(CLI::Range(10.0, 60000.0));
  cmd->add_option("--invalid-every", o->invalid_every, "every Nth version is invalid on purpose (default 10; 0: none)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--warmup", o->warmup_s, "seconds before the RSS and misses are judged (default 60, at most half the soak)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--bare-seconds", o->bare_s, "bare timer loop before and after (default 10)")->check(CLI::Range(1.0, 600.0));
  cmd->add_option("--domain", o->domain, "DDS domain id (default: FUZZYRL_DOMAIN or 90)")->check(CLI::Range(0, 232));
  cmd->add_option("--run-dir", o->run_dir, "run folder (default <runs root>/soak-<UTC stamp>; runs root: FUZZYRL_RUNS or runs/)");
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
