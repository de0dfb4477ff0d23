// `fuzzyrl demo [--plant cartpole|ib] [--quick] [--run-dir DIR]`: the main job (README
// command 1). Starts, as separate processes on this host, the plant node (real
// time), the controller and the trainer node (`fuzzyrl trainer run --record`), and
// watches them: the trainer publishes the exploration policy, records data over DDS,
// trains the world model, searches with FPSRL and hot-swaps better policies into the
// running controller while the plant runs; after its planned rounds it searches on
// until the pole swings up and stays up in the newest live episodes of the active
// version (`--until-live-success`), within the run's time bound.
// With `--plant ib` the trainer learns from a batch data set the demo generates first
// (`fuzzyrl dataset --plant ib`: an IB data set holds the benchmark's latent state,
// which the real-fitness restarts need and no topic carries), searches with FPSRL on
// the paper's PSO-P + AMIFS features (`--method fgprl`: FGPRL) from the live episodes'
// start, and hot-swaps into the controller that runs the IB plant node; until the
// first swap the controller holds (zero deltas). The report sets the last deployed
// version's live return beside the hold's (`live_vs_hold`).
// The demo prints progress (phase, evaluations, best model fitness, live penalty per
// episode, swaps), and at the end a summary per deployed version (live penalty and
// success rate), swaps, deadline misses and lateness, and writes report.json/report.md
// and PNG plots into the run folder. Every child is stopped at the end, also on
// failure (and dies with the demo: PR_SET_PDEATHSIG).
//
// Live penalty: minus the sum of the rewards of one plant episode, from the plant
// node's recording, only over complete episodes run entirely by one policy version.
// Cart-pole: the steps outside the goal |theta| < 0.5, |rho| < 0.5 (reward -1 there,
// 0 inside). IB: the episode's cost, sum of c + 3 f (the live return is its negative).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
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
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/recording_follower.hpp"
#include "idl/dds_endpoints.hpp"
#include "idl/dds_participant.hpp"
#include "idl/topics.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "tools/cli/child_process.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/plant_trace.hpp"
#include "tools/cli/runs.hpp"
#include "tools/cli/shadow_options.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The offline swing-up (swingup_offline.csv): 500 steps of 0.02 s, 10 s from hanging.
constexpr std::uint64_t kOfflineSwingupSteps = 500;

std::atomic<bool> g_demo_stop{false};
void on_demo_signal(int) { g_demo_stop.store(true); }

struct DemoOptions {
  // Shadow promotion (the trainer's --shadow): every learned version runs beside the
  // active one for shadow.min_cycles observations before it may act.
  bool shadow = true;
  dds::ShadowCriteria shadow_criteria;
  std::string plant = "cartpole";
  bool quick = false;
  std::string run_dir;
  int domain = -1;
  std::uint64_t seed = 1;
  bool json = false;
  bool no_plots = false;
  int live_episodes = -1;  // passed to the trainer (live selection; 0: off; -1: the plan's)
  // Passed to the trainer (data aggregation; 0: off). On by default, the standard
  // remedy for a model the search exploits; measured gain not significant: the final
  // policy's real test penalty had median 93.4 with it and 104.6 without over three
  // full runs each, ranges overlapping (docs/notes/node.md).
  int aggregate_every = 2;
  int states = 0;  // model-fitness start states of the trainer (0: the plan's)
  int horizon = 0;  // model-fitness rollout steps of the trainer (0: the plan's)
  // IB: the trainer's model-fitness start states. Every live episode starts from the
  // benchmark's reset state at the live setpoint, so the fitness starts there too
  // ("live"): from the paper's window starts the learned policies beat the hold on
  // those states and lose to it live, and from the data's reset rows (the paper's ten
  // setpoints) they beat it offline and only draw with it live at setpoint 50
  // (docs/notes/node.md).
  std::string ib_starts = "live";
  std::string method = "fpsrl";  // IB: fpsrl or fgprl; the cart-pole runs FPSRL
  int until_live_success = -1;  // cart-pole: -1 the plan's (full 5, quick 2), 0 off
  double failure_penalty = -1;  // cart-pole: -1 the plan's
  double goal_shaping = -1;     // cart-pole: -1 the plan's
  std::string extra_swarm;      // cart-pole: "fresh" or "continue"; empty: the plan's
  int swarms = 0;               // FPSRL: independent swarms taking the rounds in turn; 0: the plan's
};

// Sizes of one demo run.
struct DemoPlan {
  std::string method = "fpsrl";
  double period = 0.02;  // plant step period in wall seconds
  int episode_steps = 300;
  double record_s = 120;
  // 6 rules in mirrored pairs: 28 parameters. At 100,000 evaluations they swing up
  // more start states than 4 rules (19 parameters), which stall earlier
  // (docs/notes/node.md); at the quick plan's 10,000, 4 rules are as good. The rounds
  // are publish checks of continuing swarms (`swarms` below). The horizon is the paper's 500:
  // against 300 (half the CPU) it held the pole from more test states offline on three
  // demos' data and in two full demos (89 / 78 % against 80 / 69 %, docs/notes/node.md);
  // 100,000 evaluations take about 2 minutes on two cores.
  int rules = 6, particles = 100, rounds = 10, iterations = 100, states = 50, horizon = 500;
  int model_epochs = 0, model_patience = 0;
  std::string topology = "ring";
  // After the planned rounds the trainer searches on until the active version has swung
  // up and held the pole in this many live episodes in a row (its --until-live-success),
  // within search_s: the full run's 100,000 planned evaluations take about 120 s live
  // (180 s before the fitness stopped rollouts that cannot beat their particle's best),
  // so up to about 240 s more are left for the extra rounds before the deadline. With
  // two swarms (below) 20 of 22 full runs met the rule, the last 8 of 8
  // (docs/notes/node.md, "The default demo").
  int until_live_success = 5;
  // The trainer's --failure-penalty: the model fitness charges 50 per start state that
  // does not end in the goal (beyond the paper). Offline on three demos' data at the full
  // plan's budget it raised the share of test states swung up and held from 67/74/70 %
  // to 94/87/82 % (20: 73/77/88 %, 100: 89/72 %), the paper's penalty from 79/89/105 to
  // 94/93/100 (docs/notes/node.md). The quick plan keeps the paper's fitness (0).
  double failure_penalty = 50;
  // The trainer's --goal-shaping (beyond the paper): 0 here.
  double goal_shaping = 0;
  // Whether the extra rounds run a fresh swarm (the trainer's --fresh-extra-swarm)
  // instead of continuing the planned one. By the end of the planned 100,000
  // evaluations one swarm has mostly stalled and where it stalls varies widely with its
  // seed, so a second draw looked worth more than more of the first; in four full demos
  // it was not better (docs/notes/node.md), so the plan continues.
  bool fresh_extra_swarm = false;
  // Independent swarms taking the rounds in turn (the trainer's --lineages): each gets
  // half the planned rounds (50,000 evaluations), the extra rounds go on in turn, the
  // best of either is deployed. Every swarm's model fitness stops moving after about
  // 50,000 evaluations, wherever its draw put it, so a second draw is worth more than
  // the second half of the first: offline on one data set (five seeds) the test states
  // held went from median 82 % to 89 %, and on the four seeds whose one-swarm demos
  // took longest the rule was met in 4 of 4 (3 of 4 with one swarm), test states held
  // median 93.5 % against 87.5 % (docs/notes/node.md).
  int swarms = 2;
  double search_s = 360;
  // Complete live episodes of the controller's hold before the trainer starts (IB: the
  // live comparison is against the hold in the same run, and a fast search would
  // otherwise swap before one has ended).
  int hold_episodes = 0;
  int watch_episodes = 5;   // complete episodes under the final policy, after the trainer
  double deadline_s = 570;  // everything, hard bound
  // IB only: FGPRL sizes, FPSRL's features (the first K of each list; PSO-P labels
  // this many data-set states), and the batch data set (trajectories per setpoint x steps).
  int population = 40, generations = 8;
  int features_top = 0, feature_states = 400;
  // Live selection (the trainer's --live-episodes, --live-margin; 0: off).
  int live_episodes = 0;
  double live_margin = 0.05;
  int data_per_setpoint = 10, data_steps = 1000;
};

// The live IB plant's setpoint p: the plant node runs at it, and the trainer's "live"
// fitness starts score there.
constexpr double kIbLiveSetpoint = 50;
// What the IB demo shows live: the last deployed version's mean return at least this
// many percent above the hold's, each over at least this many live episodes.
constexpr double kIbLiveGainTarget = 5;
constexpr int kIbLiveMinEpisodes = 10;
// The final policy's offline check on the real IB: this many live starts (test seeds).
constexpr int kIbRealTestStates = 50;

// The IB plan: FPSRL (or FGPRL) on a generated batch data set (the paper's 10
// setpoints), the plant node stepping the benchmark every 20 ms of wall time (its
// nominal step is 1 s, a number with no physics behind it), 100-step episodes as the
// paper's horizon.
DemoPlan ib_plan(bool quick, const std::string& method) {
  DemoPlan p;
  p.method = method;
  p.until_live_success = 0;  // the IB has no goal to hold (or to end in)
  p.failure_penalty = 0;
  p.episode_steps = 100;
  // The live starts differ only in the reset's noise (c and f within a few units), so
  // the model's rollouts from them nearly agree: from 10 of them FGPRL found the same
  // policies as from 50, five times faster. FPSRL's last versions carried over better
  // from 50 (docs/notes/node.md).
  p.states = method == "fpsrl" ? 50 : 10;
  p.horizon = 100;
  // FPSRL (the default): the paper's IB structure, 2 rules per action on the first 2
  // features of each PSO-P + AMIFS list (complexity 129), 5 rounds of 100 x 100
  // (50,000 evaluations, about a minute of search on two cores). From live starts it
  // beat the hold on the real IB by 7-13 % where FGPRL's deeper trees, at a fifth of
  // the budget, exploited the model and ranged from -9 to +5 % (docs/notes/node.md).
  p.rules = 2;
  p.features_top = 2;
  p.particles = 100;
  p.iterations = 100;
  p.rounds = method == "fpsrl" ? 5 : 6;
  // Live selection: a version that runs more than 2 % worse live than an earlier one
  // (each over 5 or more episodes; an episode's spread is about 0.6 % of its return)
  // hands back to it. The model's later optima are not always better on the plant: in
  // one of three offline runs the fifth of five versions ran 11 points worse than the
  // second (docs/notes/node.md).
  p.live_episodes = 5;
  p.live_margin = 0.02;
  // FPSRL: two swarms taking the rounds in turn, as on the cart-pole (the demos of
  // docs/RESULTS.md ran so; offline one swarm did as well, docs/notes/node.md).
  p.swarms = method == "fpsrl" ? 2 : 1;
  // FGPRL: about 30 s of search on two cores.
  p.population = 80;
  p.generations = 10;
  p.search_s = 300;
  p.hold_episodes = kIbLiveMinEpisodes;
  p.watch_episodes = kIbLiveMinEpisodes;
  p.deadline_s = 570;
  if (quick) {
    // 40 trajectories of 300 steps (--ib-starts reset draws 2 x 10 disjoint train and
    // test rows from them).
    p.data_per_setpoint = 4;
    p.data_steps = 300;
    p.population = 20;
    p.generations = 4;
    p.particles = 20;
    p.iterations = 5;
    p.states = 10;
    p.feature_states = 100;
    p.rounds = 2;
    p.search_s = 60;
    p.hold_episodes = 2;
    p.watch_episodes = 3;
    p.deadline_s = 240;
  }
  return p;
}

// The mountain car plan: as the cart-pole's, FPSRL on data recorded live under random
// forces, at the registry's T = 200 (4 s episodes at 50 Hz). Offline on 10,000 rows
// (`fuzzyrl dataset --plant mountaincar`) 2 rules and 10,000 evaluations reached the
// goal from all 100 test starts (docs/notes/cartpole.md), so the plan is small: 60 s of
// recording (3,000 transitions), 4 rounds of 100 x 50 from 100 start states.
DemoPlan mountaincar_plan(bool quick, const std::string& /*method*/) {
  DemoPlan p;
  p.episode_steps = 200;
  p.record_s = quick ? 30 : 60;
  p.rules = 2;
  p.particles = quick ? 30 : 100;
  p.iterations = quick ? 20 : 50;
  p.rounds = quick ? 2 : 4;
  p.states = quick ? 30 : 100;
  p.horizon = 200;
  p.until_live_success = quick ? 2 : 3;
  p.failure_penalty = 0;
  p.swarms = 1;
  p.search_s = quick ? 60 : 120;
  p.watch_episodes = quick ? 3 : 5;
  p.deadline_s = quick ? 180 : 300;
  return p;
}

DemoPlan cartpole_plan(bool quick, const std::string& /*method*/) {
  DemoPlan p;
  if (quick) {
    // The recording is the long part (real time); the search is cheap at 30 states x
    // 200 steps (~10,000 evaluations in ~15 s on 2 cores), and offline, on 2,250 rows,
    // 5,000 evaluations already swing up a third of the test states (docs/notes/node.md).
    p.episode_steps = 200;
    p.record_s = 45;
    p.rules = 4;
    p.particles = 50;
    p.rounds = 4;
    p.iterations = 50;
    p.states = 30;
    p.horizon = 200;
    p.search_s = 60;
    // Two held episodes in a row, searched for within the same 60 s bound (the planned
    // rounds take about 15 s): the test suite's run stays short.
    p.until_live_success = 2;
    p.failure_penalty = 0;
    p.swarms = 1;  // 10,000 evaluations: too few to split
    // Enough episodes under the final policy for its mean to be worth comparing.
    p.watch_episodes = 8;
    p.deadline_s = 240;
  }
  return p;
}

// The plants with a demo: each plant's plan (a plant of the registry without one has no
// demo yet).
using PlanMaker = DemoPlan (*)(bool quick, const std::string& method);
const std::map<std::string, PlanMaker>& demo_plans() {
  static const std::map<std::string, PlanMaker> plans{
      {"cartpole", cartpole_plan}, {"ib", ib_plan}, {"mountaincar", mountaincar_plan}};
  return plans;
}

DemoPlan plan_for(const std::string& plant, bool quick, const std::string& method) {
  return demo_plans().at(plant)(quick, method);
}

// The final policy on the real plant from the fitness's test start states: a figure
// that does not hang on which few start states the live episodes drew. Cart-pole: the
// paper's test protocol (100 states, T = 500, gamma 0.994). IB: the benchmark's reset
// at the live setpoint (the test seeds), summed undiscounted over the episode as the
// live return, beside the hold (zero deltas) on the same states. Null where it cannot
// be computed.
nlohmann::json real_test_figures(const DemoPlan& plan, const std::string& plant, const fs::path& trainer_dir,
                                 std::uint64_t version) {
  const bool ib = plant == "ib";
  const fs::path file = trainer_dir / "policies" / ("v" + std::to_string(version) + ".json");
  if (version == 0 || !fs::exists(file)) return nullptr;
  try {
    trainer::FitnessSetup setup;
    setup.real = true;
    setup.states = trainer::StateSet::kTest;
    if (ib) {
      setup.plant = "ib";
      setup.data_path = (trainer_dir / "data.csv").string();
      setup.ib_starts = trainer::IbStarts::kLive;
      setup.ib_setpoint = kIbLiveSetpoint;
      setup.n_states = kIbRealTestStates;
      setup.horizon = plan.episode_steps;
      setup.gamma = 1.0;
    } else {
      setup.plant = plant;  // the registry's T and gamma
      setup.n_states = 100;
    }
    auto engine = trainer::make_fitness_engine(setup);
    const trainer::ResolvedSetup r = trainer::resolve(setup);
    std::vector<policy::Policy> policies{policy::read_policy_file(file.string())};
    if (ib) {
      policy::Policy hold = policies[0];
      hold.kind = policy::PolicyKind::kFuzzy;
      for (policy::RuleBase& b : hold.rule_bases) {
        b.rules.assign(1, policy::Rule{});  // one rule, no inputs, output 0: zero deltas
      }
      policies.push_back(hold);
    }
    std::vector<policy::CompiledPolicy> compiled;
    std::vector<const policy::CompiledPolicy*> ptrs;
    for (const policy::Policy& p : policies) compiled.push_back(policy::CompiledPolicy::compile(p, engine->spec()));
    for (const policy::CompiledPolicy& c : compiled) ptrs.push_back(&c);
    std::vector<trainer::FitnessResult> out(ptrs.size());
    engine->evaluate(ptrs, out);
    nlohmann::json j{{"version", version}, {"states", r.n_states}, {"horizon", r.horizon}, {"gamma", r.gamma},
                     {"penalty", -out[0].fitness}};
    if (ib) {
      j["start"] = "live";  // the benchmark's reset at the live setpoint
      j["setpoint"] = kIbLiveSetpoint;
      j["return"] = out[0].fitness;
      j["hold_return"] = out[1].fitness;
    } else {
      j["success_rate"] = out[0].success_rate;
    }
    return j;
  } catch (const std::exception& e) {
    return {{"error", e.what()}};
  }
}

// v with `digits` decimals.
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

nlohmann::json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  // The last non-empty line holds the one JSON object a --json command prints.
  std::string text = ss.str(), last;
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);) {
    if (!l.empty()) last = l;
  }
  try {
    return nlohmann::json::parse(last);
  } catch (const std::exception&) {
    return nullptr;
  }
}

// Controller statistics from its status topic (latest sample).
struct StatusWatch {
  std::mutex mutex;
  std::optional<msg::ControllerStatus> last;
};

void run_demo(const DemoOptions& o) {
  if (demo_plans().count(o.plant) == 0) {
    std::string known;
    for (const auto& [plant, make] : demo_plans()) {
      if (!known.empty()) known += ", ";
      known += plant;
    }
    throw UserError("--plant must be one of " + known + " (the plants with a demo), got '" + o.plant + "'");
  }
  const bool ib = o.plant == "ib";
  if (o.method != "fpsrl" && o.method != "fgprl") throw UserError("--method must be fpsrl or fgprl, got '" + o.method + "'");
  if (!ib && o.method != "fpsrl") throw UserError("--method fgprl: the " + o.plant + " demo runs FPSRL (the IB runs either)");
  DemoPlan plan = plan_for(o.plant, o.quick, o.method);
  if (o.states > 0) plan.states = o.states;
  if (o.live_episodes >= 0) plan.live_episodes = o.live_episodes;
  if (o.horizon > 0) plan.horizon = o.horizon;
  if (o.until_live_success >= 0) {
    if (ib && o.until_live_success > 0) throw UserError("--until-live-success: the IB has no goal to hold (cart-pole only)");
    plan.until_live_success = o.until_live_success;
  }
  if (o.failure_penalty >= 0) {
    if (ib && o.failure_penalty > 0) throw UserError("--failure-penalty: the IB has no goal to end in (cart-pole only)");
    plan.failure_penalty = o.failure_penalty;
  }
  if (!o.extra_swarm.empty()) {
    if (o.extra_swarm != "fresh" && o.extra_swarm != "continue") {
      throw UserError("--extra-swarm: '" + o.extra_swarm + "' is neither fresh nor continue");
    }
    if (ib) throw UserError("--extra-swarm: the IB demo has no extra rounds (cart-pole only)");
    plan.fresh_extra_swarm = o.extra_swarm == "fresh";
  }
  if (o.swarms > 0) {
    if (plan.method != "fpsrl" && o.swarms > 1) throw UserError("--swarms: FGPRL runs one search (FPSRL only)");
    plan.swarms = o.swarms;
  }
  if (o.goal_shaping >= 0) {
    if (ib && o.goal_shaping > 0) throw UserError("--goal-shaping: the IB has no pole to raise (cart-pole only)");
    plan.goal_shaping = o.goal_shaping;
  }
  const int domain = o.domain >= 0 ? o.domain : dds::domain_from_env();
  const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
  const fs::path controller_exe = bin / "fuzzyrl-controller";
  const fs::path self_exe = bin / "fuzzyrl";
  if (!fs::exists(controller_exe)) throw UserError("controller executable not found: " + controller_exe.string() + " (build the fuzzyrl-controller target)");
  const fs::path config = fs::path(FUZZYRL_SOURCE_DIR) / "config" / "controller" / (o.plant + ".toml");
  if (!fs::exists(config)) throw UserError("controller config not found: " + config.string());
  fs::path run = o.run_dir;
  if (run.empty()) run = default_run_dir("demo", o.plant);
  fs::create_directories(run);
  run = fs::absolute(run);
  const double period = plan.period;
  std::fprintf(stderr, "demo: %s%s, domain %d, run folder %s\n", o.plant.c_str(), o.quick ? " (quick)" : "", domain,
               run.c_str());

  struct sigaction sa {};
  sa.sa_handler = on_demo_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  g_demo_stop.store(false);

  // Children are stopped in reverse order on every way out of this function.
  std::vector<Child> children;
  struct Reaper {
    std::vector<Child>& c;
    ~Reaper() {
      for (auto it = c.rbegin(); it != c.rend(); ++it) it->stop(5.0);
    }
  } reaper{children};

  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const std::string dom = std::to_string(domain);

  // The demo listens to the controller's status for its timing figures.
  auto watch = std::make_shared<StatusWatch>();
  dds::DdsNode dds_node(domain, "fuzzyrl-demo", dds::Role::kTrainer);
  dds_node.make_reader<msg::ControllerStatus>(dds::kControllerStatusTopic, dds::qos::kStatusReader,
                                              [watch, plant = o.plant](const msg::ControllerStatus& s) {
                                                if (s.plant() != plant) return;
                                                std::lock_guard lock(watch->mutex);
                                                watch->last = s;
                                              });

  // IB: the batch data set the trainer learns from, generated before anything starts.
  const fs::path ib_data = run / "ib_data.csv";
  const fs::path ib_features_model = run / "features_model.json", ib_features = run / "features.json";
  // A preparation step runs to its end (bounded) before the live part starts.
  auto finish_step = [&](Child& step, const std::string& what, const fs::path& log) {
    const double until = elapsed() + 180;
    while (step.alive() && elapsed() < until && !g_demo_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    step.stop(2.0);
    if (step.exit_code() != 0) {
      throw std::runtime_error(what + " failed (exit " + std::to_string(step.exit_code()) + "), see " + log.string());
    }
  };
  if (ib) {
    std::fprintf(stderr, "demo [%5.1fs] phase: generating the IB data set (%d setpoints x %d trajectories x %d steps)\n",
                 elapsed(), 10, plan.data_per_setpoint, plan.data_steps);
    Child gen = spawn("demo", "dataset",
                      {self_exe.string(), "dataset", "--plant", "ib", "--out", ib_data.string(), "--seed",
                       std::to_string(o.seed), "--trajectories", std::to_string(10 * plan.data_per_setpoint), "--per-setpoint",
                       std::to_string(plan.data_per_setpoint), "--steps",
                       std::to_string(plan.data_steps)},
                      run / "dataset.out", run / "dataset.log");
    finish_step(gen, "generating the IB data set", run / "dataset.log");
    if (plan.method == "fpsrl") {
      // FPSRL's structure: the paper's feature lists (PSO-P labels on a world model,
      // then AMIFS), from the same batch data before the plant starts.
      std::fprintf(stderr, "demo [%5.1fs] phase: the PSO-P + AMIFS feature lists (a world model, then %d labelled states)\n",
                   elapsed(), plan.feature_states);
      Child model = spawn("demo", "features-model",
                          {self_exe.string(), "model", "train", "--plant", "ib", "--data", ib_data.string(), "--out",
                           ib_features_model.string(), "--seed", std::to_string(o.seed)},
                          run / "features_model.out", run / "features_model.log");
      finish_step(model, "training the feature selection's world model", run / "features_model.log");
      Child select = spawn("demo", "features",
                           {self_exe.string(), "select-features", "--plant", "ib", "--model", ib_features_model.string(),
                            "--data", ib_data.string(), "--out", ib_features.string(), "--states",
                            std::to_string(plan.feature_states), "--seed", std::to_string(o.seed)},
                           run / "features.out", run / "features.log");
      finish_step(select, "selecting the IB features", run / "features.log");
    }
  }

  // The demo stops both itself; these bounds only matter if it cannot.
  const double plant_duration = plan.deadline_s + 30;
  children.push_back(spawn("demo", "controller",
                           {controller_exe.string(), "--config", config.string(), "--domain", dom, "--seconds",
                            std::to_string(static_cast<int>(plan.deadline_s + 40))},
                           run / "controller.out", run / "controller.log"));
  std::vector<std::string> plant_args{self_exe.string(), "plant", "run", "--plant", o.plant, "--mode", "realtime", "--steps",
                                      std::to_string(plan.episode_steps), "--episodes", "1000000", "--duration",
                                      std::to_string(plant_duration), "--period", std::to_string(period), "--seed",
                                      std::to_string(o.seed), "--record", (run / "plant_record.csv").string(), "--domain", dom,
                                      "--discovery-timeout", "30", "--json"};
  if (ib) plant_args.insert(plant_args.end(), {"--setpoint", std::to_string(kIbLiveSetpoint)});
  children.push_back(spawn("demo", "plant", plant_args, run / "plant.json", run / "plant.log"));

  hil::RecordingFollower tracker(run / "plant_record.csv", static_cast<std::uint64_t>(plan.episode_steps), period);
  const auto print_episode = [&](const hil::RecordedEpisode& ep) {
    if (ib) {
      std::fprintf(stderr, "demo [%5.1fs] episode %llu (policy v%llu%s): live return %.1f over %d steps\n", elapsed(),
                   static_cast<unsigned long long>(ep.index), static_cast<unsigned long long>(ep.version),
                   ep.mixed ? ", swapped during it" : "", ep.figures.ret, plan.episode_steps);
    } else {
      std::fprintf(stderr, "demo [%5.1fs] episode %llu (policy v%llu%s): live penalty %.0f/%d%s\n", elapsed(),
                   static_cast<unsigned long long>(ep.index), static_cast<unsigned long long>(ep.version),
                   ep.mixed ? ", swapped during it" : "", ep.figures.penalty(), plan.episode_steps,
                   ep.figures.held_goal(plan.episode_steps) ? ", success" : "");
    }
  };
  if (plan.hold_episodes > 0) {
    std::fprintf(stderr, "demo [%5.1fs] the controller holds; %d live episodes of the hold before the trainer starts\n",
                 elapsed(), plan.hold_episodes);
    const double wait_s = plan.hold_episodes * plan.episode_steps * period * 3 + 60, wait_bound = elapsed() + wait_s;
    int held = 0;
    while (held < plan.hold_episodes && !g_demo_stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      for (const auto& ep : tracker.poll()) {
        print_episode(ep);
        if (ep.version == 0 && !ep.mixed) ++held;
      }
      if (!children[0].alive() || !children[1].alive()) {
        const bool plant_gone = !children[1].alive();
        throw std::runtime_error(std::string("the ") + (plant_gone ? "plant node" : "controller") + " stopped before the hold ran " +
                                 std::to_string(plan.hold_episodes) + " episodes, see " +
                                 (run / (plant_gone ? "plant.log" : "controller.log")).string());
      }
      if (elapsed() > wait_bound) {
        throw std::runtime_error("the hold ran " + std::to_string(held) + " of " + std::to_string(plan.hold_episodes) +
                                 " live episodes within " + fixed(wait_s, 0) + " s, see " + (run / "plant.log").string());
      }
    }
  }
  std::vector<std::string> targs{self_exe.string(), "trainer", "run", "--plant", o.plant, "--method", plan.method,
                                 "--run-dir", (run / "trainer").string(), "--domain", dom, "--seed", std::to_string(o.seed),
                                 "--rounds", std::to_string(plan.rounds), "--states", std::to_string(plan.states),
                                 "--horizon", std::to_string(plan.horizon), "--search-seconds", std::to_string(plan.search_s),
                                 "--discovery-timeout", "30", "--json"};
  if (ib) {
    targs.insert(targs.end(), {"--data", ib_data.string(), "--ib-starts", o.ib_starts, "--ib-setpoint",
                               std::to_string(kIbLiveSetpoint)});
    if (plan.method == "fpsrl") {
      targs.insert(targs.end(), {"--features", ib_features.string(), "--top", std::to_string(plan.features_top), "--rules",
                                 std::to_string(plan.rules), "--particles", std::to_string(plan.particles),
                                 "--iterations", std::to_string(plan.iterations)});
    } else {
      targs.insert(targs.end(), {"--population", std::to_string(plan.population), "--generations",
                                 std::to_string(plan.generations)});
    }
  } else {
    targs.insert(targs.end(), {"--record", std::to_string(plan.record_s), "--rules", std::to_string(plan.rules),
                               "--particles", std::to_string(plan.particles), "--iterations",
                               std::to_string(plan.iterations), "--topology", plan.topology});
  }
  if (plan.failure_penalty > 0) targs.insert(targs.end(), {"--failure-penalty", std::to_string(plan.failure_penalty)});
  if (plan.goal_shaping > 0) targs.insert(targs.end(), {"--goal-shaping", std::to_string(plan.goal_shaping)});
  if (plan.fresh_extra_swarm && plan.until_live_success > 0 && plan.method == "fpsrl") targs.push_back("--fresh-extra-swarm");
  if (plan.swarms > 1 && plan.method == "fpsrl") targs.insert(targs.end(), {"--lineages", std::to_string(plan.swarms)});
  if (plan.until_live_success > 0) targs.insert(targs.end(), {"--until-live-success", std::to_string(plan.until_live_success)});
  if (plan.live_episodes > 0) {
    targs.insert(targs.end(), {"--live-episodes", std::to_string(plan.live_episodes), "--live-margin",
                               std::to_string(plan.live_margin)});
  }
  if (o.shadow) {
    const dds::ShadowCriteria& sc = o.shadow_criteria;
    targs.insert(targs.end(), {"--shadow", "--shadow-cycles", std::to_string(sc.min_cycles), "--shadow-seconds",
                               std::to_string(sc.min_seconds), "--shadow-max-diff", std::to_string(sc.max_mean_diff),
                               "--shadow-max-p99", std::to_string(sc.max_p99_diff), "--shadow-timeout",
                               std::to_string(sc.run_timeout_s)});
  } else {
    targs.push_back("--no-shadow");
  }
  if (o.aggregate_every > 0 && !ib) targs.insert(targs.end(), {"--aggregate-every", std::to_string(o.aggregate_every)});
  if (plan.model_epochs > 0) {
    targs.insert(targs.end(), {"--model-epochs", std::to_string(plan.model_epochs), "--model-patience",
                               std::to_string(plan.model_patience)});
  }
  children.push_back(spawn("demo", "trainer", targs, run / "trainer.json", run / "trainer.log"));
  Child& controller = children[0];
  Child& plant = children[1];
  Child& trainer = children[2];

  hil::FileTail events(run / "trainer" / "events.jsonl");
  std::uint64_t final_version = 0;
  int swaps = 0;
  bool trainer_done = false;
  std::string failure;
  // The final version's episodes after the trainer stopped: the search's stopping rule
  // (until_live_success) looked at the episodes before, not at these.
  std::vector<hil::RecordedEpisode> after_search;
  double trainer_end = 0;
  while (!g_demo_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    for (const auto& line : events.lines()) {
      nlohmann::json e;
      try {
        e = nlohmann::json::parse(line);
      } catch (const std::exception&) {
        continue;
      }
      const std::string ev = e.value("event", "");
      if (ev == "phase") {
        std::fprintf(stderr, "demo [%5.1fs] phase: %s\n", elapsed(), e.value("phase", "").c_str());
      } else if (ev == "recording") {
        std::fprintf(stderr, "demo [%5.1fs] recording: %s observations\n", elapsed(), e["observations"].dump().c_str());
      } else if (ev == "recorded") {
        std::fprintf(stderr, "demo [%5.1fs] recorded %s transitions in %s trajectories\n", elapsed(),
                     e["rows"].dump().c_str(), e["trajectories"].dump().c_str());
      } else if (ev == "model") {
        std::fprintf(stderr, "demo [%5.1fs] world model trained in %.1f s\n", elapsed(), e.value("seconds", 0.0));
      } else if (ev == "search") {
        std::fprintf(stderr, "demo [%5.1fs] search: %s evaluations, best model fitness %.2f (active %s)\n", elapsed(),
                     e["evaluations"].dump().c_str(), e.value("best_model_fitness", 0.0),
                     e["active_model_fitness"].is_number() ? fixed(e["active_model_fitness"].get<double>(), 2).c_str() : "none");
      } else if (ev == "live") {
        final_version = e.value("version", std::uint64_t{0});
        std::fprintf(stderr, "demo [%5.1fs] version %llu is live in the controller\n", elapsed(),
                     static_cast<unsigned long long>(final_version));
      } else if (ev == "reinstated") {
        std::fprintf(stderr, "demo [%5.1fs] trainer: v%s ran worse live (penalty %.1f) than v%s (%.1f): reinstated as v%s\n",
                     elapsed(), e["replaces"].dump().c_str(), e.value("replaced_live_penalty", 0.0),
                     e["reinstates"].dump().c_str(), e.value("live_penalty", 0.0), e["version"].dump().c_str());
      } else if (ev == "live_goal") {
        const char* outcome = !e.value("met", false)                    ? "goal NOT reached in the search time"
                              : e.value("met_after_search_time", false) ? "the goal is reached and held (the streak ended after the search time)"
                                                                        : "the goal is reached and held";
        std::fprintf(stderr, "demo [%5.1fs] trainer: %s (v%s, %s live episodes in a row held the goal, %s extra rounds)\n",
                     elapsed(), outcome,
                     e["version"].dump().c_str(), e["streak"].dump().c_str(), e["extra_rounds"].dump().c_str());
      } else if (ev == "not_live") {
        std::fprintf(stderr, "demo [%5.1fs] version %s NOT live: %s\n", elapsed(), e["version"].dump().c_str(),
                     e.value("outcome", "").c_str());
      }
    }
    for (const auto& ep : tracker.poll()) {
      print_episode(ep);
      if (trainer_done && !ep.mixed && ep.version == final_version && final_version > 0) {
        after_search.push_back(ep);
      }
    }
    if (!trainer_done && !trainer.alive()) {
      trainer_done = true;
      trainer_end = elapsed();
      if (trainer.exit_code() != 0) {
        failure = "the trainer failed (exit " + std::to_string(trainer.exit_code()) + "), see " + (run / "trainer.log").string();
        break;
      }
      std::fprintf(stderr, "demo [%5.1fs] trainer finished; watching %d episodes of version %llu\n", elapsed(),
                   plan.watch_episodes, static_cast<unsigned long long>(final_version));
    }
    if (trainer_done && static_cast<int>(after_search.size()) >= plan.watch_episodes) break;
    if (!plant.alive()) {
      failure = "the plant node stopped (exit " + std::to_string(plant.exit_code()) + "), see " + (run / "plant.log").string();
      break;
    }
    if (!controller.alive()) {
      failure = "the controller stopped (exit " + std::to_string(controller.exit_code()) + "), see " + (run / "controller.log").string();
      break;
    }
    if (elapsed() > plan.deadline_s || (trainer_done && elapsed() - trainer_end > plan.watch_episodes * plan.episode_steps * period * 2 + 15)) {
      if (!trainer_done) failure = "deadline of " + fixed(plan.deadline_s, 0) + " s reached before the trainer finished";
      break;
    }
  }
  if (g_demo_stop && failure.empty()) failure = "stopped by a signal";

  // Stop in order: trainer, plant (prints its summary), controller.
  std::optional<msg::ControllerStatus> status;
  {
    std::lock_guard lock(watch->mutex);
    status = watch->last;
  }
  trainer.stop(5.0);
  plant.stop(10.0);
  controller.stop(5.0);
  tracker.poll();

  // ---- summary ----
  const nlohmann::json plant_summary = read_json_file(run / "plant.json");
  const nlohmann::json trainer_summary = read_json_file(run / "trainer.json");
  std::uint64_t explore_version = 0;
  if (trainer_summary.is_object() && trainer_summary.contains("exploration_version")) {
    explore_version = trainer_summary["exploration_version"].get<std::uint64_t>();
  }
  if (trainer_summary.is_object()) swaps = trainer_summary.value("swaps", 0);
  std::map<std::uint64_t, std::vector<const hil::RecordedEpisode*>> by_version;
  for (const auto& e : tracker.all()) {
    if (!e.mixed) by_version[e.version].push_back(&e);
  }
  nlohmann::json versions = nlohmann::json::array();
  auto stats = [&](std::uint64_t v) {
    const auto& eps = by_version[v];
    double pen = 0, succ = 0;
    for (const auto* e : eps) {
      pen += e->figures.penalty();
      succ += e->figures.held_goal(plan.episode_steps) ? 1 : 0;
    }
    const double n = static_cast<double>(eps.size());
    double sq = 0;  // the spread over episodes: sample standard deviation
    for (const auto* e : eps) sq += (e->figures.penalty() - pen / n) * (e->figures.penalty() - pen / n);
    const nlohmann::json none(nullptr);
    return nlohmann::json{{"version", v}, {"episodes", eps.size()},
                          {"mean_penalty", eps.empty() ? none : nlohmann::json(pen / n)},
                          {"mean_return", eps.empty() ? none : nlohmann::json(-pen / n)},
                          {"sd_return", eps.size() < 2 ? none : nlohmann::json(std::sqrt(sq / (n - 1)))},
                          {"success_rate", eps.empty() || ib ? none : nlohmann::json(succ / n)}};
  };
  for (const auto& [v, eps] : by_version) {
    nlohmann::json s = stats(v);
    s["role"] = v == 0 ? (ib ? "hold (zero deltas, before the first swap)" : "hold (no policy yet)")
                : v == explore_version ? "exploration" : v == final_version ? "final" : "intermediate";
    if (trainer_summary.is_object()) {
      for (const auto& p : trainer_summary["published"]) {
        if (p["version"] == v && p.contains("model_fitness")) s["model_fitness"] = p["model_fitness"];
        if (p["version"] == v && p.contains("shadow")) s["shadow"] = p["shadow"];
      }
      // A reinstated version runs an earlier version's policy again (live selection).
      for (const auto& r : trainer_summary.value("reinstated", nlohmann::json::array())) {
        if (r["version"] == v) {
          s["reinstates"] = r["reinstates"];
          s["role"] = s["role"].get<std::string>() + ", reinstates v" + r["reinstates"].dump();
        }
      }
    }
    versions.push_back(s);
  }
  nlohmann::json report{{"plant", o.plant}, {"quick", o.quick}, {"domain", domain}, {"run_dir", run.string()},
                        {"seconds", elapsed()}, {"episode_steps", plan.episode_steps}, {"swaps", swaps},
                        {"exploration_version", explore_version}, {"final_version", final_version},
                        {"versions", versions}, {"ok", failure.empty()}};
  // Every candidate that ran in the shadow slot, promoted or not (one that failed
  // never acted, so it has no episodes above).
  nlohmann::json shadow_runs = nlohmann::json::array();
  if (trainer_summary.is_object()) {
    for (const auto& p : trainer_summary.value("published", nlohmann::json::array())) {
      if (!p.contains("shadow")) continue;
      nlohmann::json r = p["shadow"];
      r["version"] = p["version"];
      r["outcome"] = p.value("outcome", "");
      shadow_runs.push_back(r);
    }
  }
  report["shadow"] = {{"enabled", o.shadow}, {"min_cycles", o.shadow_criteria.min_cycles},
                      {"max_mean_diff", o.shadow_criteria.max_mean_diff}, {"runs", shadow_runs}};
  report["exploration_penalty"] = explore_version ? stats(explore_version)["mean_penalty"] : nlohmann::json(nullptr);
  report["final_penalty"] = final_version && final_version != explore_version ? stats(final_version)["mean_penalty"] : nlohmann::json(nullptr);
  report["final_success_rate"] = final_version && final_version != explore_version ? stats(final_version)["success_rate"] : nlohmann::json(nullptr);
  if (!after_search.empty()) {
    double pen = 0, held = 0;
    for (const hil::RecordedEpisode& e : after_search) {
      pen += e.figures.penalty();
      held += e.figures.held_goal(plan.episode_steps) ? 1 : 0;
    }
    const double n = static_cast<double>(after_search.size());
    report["final_after_search"] = {{"version", final_version}, {"episodes", after_search.size()},
                                    {"mean_penalty", pen / n},
                                    {"success_rate", ib ? nlohmann::json(nullptr) : nlohmann::json(held / n)}};
  } else {
    report["final_after_search"] = nullptr;
  }
  if (ib) {
    // No exploration policy on the IB: the baseline is the controller's hold (v0).
    report["method"] = plan.method;
    report["hold_return"] = by_version.count(0) ? stats(0)["mean_return"] : nlohmann::json(nullptr);
    report["final_return"] = final_version ? stats(final_version)["mean_return"] : nlohmann::json(nullptr);
    // The live test: the last deployed version against the hold, each over its own
    // live episodes of this run (from the reset state at the live setpoint).
    nlohmann::json live{{"target_percent", kIbLiveGainTarget}, {"min_episodes", kIbLiveMinEpisodes},
                        {"hold", stats(0)}, {"final", final_version ? stats(final_version) : nlohmann::json(nullptr)},
                        {"gain_percent", nullptr}, {"met", false}};
    const nlohmann::json& h = live["hold"];
    const nlohmann::json& f = live["final"];
    if (final_version && !h["mean_return"].is_null() && !f["mean_return"].is_null()) {
      const double hold_return = h["mean_return"].get<double>(), final_return = f["mean_return"].get<double>();
      const double gain = 100.0 * (final_return - hold_return) / std::fabs(hold_return);
      live["gain_percent"] = gain;
      live["met"] = gain >= kIbLiveGainTarget && h["episodes"].get<int>() >= kIbLiveMinEpisodes &&
                    f["episodes"].get<int>() >= kIbLiveMinEpisodes;
    }
    report["live_vs_hold"] = live;
  }
  // Offline, seconds at most: the final policy on the real plant from the test states.
  report["final_real_test"] = final_version && final_version != explore_version
                                  ? real_test_figures(plan, o.plant, run / "trainer", final_version)
                                  : nlohmann::json(nullptr);
  if (!failure.empty()) report["failure"] = failure;
  if (status) {
    report["controller"] = {{"cycles", status->cycles()}, {"deadline_misses", status->deadline_misses()},
                            {"lateness_p50_us", status->lateness_p50_us()}, {"lateness_p99_us", status->lateness_p99_us()},
                            {"lateness_max_us", status->lateness_max_us()}, {"exec_p99_us", status->exec_p99_us()},
                            {"rejections", status->rejections()}, {"hold_entries", status->hold_entries()},
                            {"active_version", status->active_version()}};
  }
  if (plant_summary.is_object()) {
    report["plant"] = {{"steps", plant_summary["steps"]}, {"deadline_misses", plant_summary["deadline_misses"]},
                       {"stale_steps", plant_summary["stale_steps"]}, {"late_us", plant_summary["late_us"]},
                       {"e2e_us", plant_summary["e2e_us"]}, {"stop_reason", plant_summary["stop_reason"]}};
  }
  if (trainer_summary.is_object()) {
    report["trainer"] = {{"evaluations", trainer_summary["evaluations"]},
                         {"pruned_evaluations", trainer_summary.value("pruned_evaluations", nlohmann::json(nullptr))},
                         {"best_model_fitness", trainer_summary["best_model_fitness"]},
                         {"published", trainer_summary["published"]}, {"recorded", trainer_summary.value("recorded", nlohmann::json(nullptr))},
                         {"rounds", trainer_summary.value("rounds", nlohmann::json(nullptr))},
                         {"search_seconds", trainer_summary.value("search_seconds", nlohmann::json(nullptr))},
                         {"live_goal", trainer_summary.value("live_goal", nlohmann::json(nullptr))}};
  }
  // Plots (bounded; a failure here is reported, not fatal).
  nlohmann::json plots = nlohmann::json::array();
  if (!o.no_plots) {
    // Cart-pole: the final policy from the hanging state, offline on the real plant
    // (milliseconds), for the swing-up plot when no live episode of it swung up.
    if (o.plant == "cartpole" && final_version && final_version != explore_version) {
      const fs::path pol = run / "trainer" / "policies" / ("v" + std::to_string(final_version) + ".json");
      try {
        const std::string csv = policy_trace_csv("cartpole", {std::numbers::pi, 0.0, 0.0, 0.0},
                                                 policy::read_policy_file(pol.string()), kOfflineSwingupSteps, o.seed);
        std::ofstream(run / "swingup_offline.csv", std::ios::binary | std::ios::trunc) << csv;
      } catch (const std::exception& e) {
        report["swingup_offline_error"] = e.what();
      }
    }
    const fs::path script = fs::path(FUZZYRL_SOURCE_DIR) / "tools" / "plots" / "demo_plots.py";
    const std::string cmd = "timeout 60 /usr/bin/python3 '" + script.string() + "' '" + run.string() + "' > '" +
                            (run / "plots.log").string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    for (const char* name : {"live_penalty.png", "learning_curve.png", "swingup.png", "trajectory.png", "rules.png"}) {
      if (fs::exists(run / name)) plots.push_back((run / name).string());
    }
    if (rc != 0) report["plots_error"] = "plot script failed, see " + (run / "plots.log").string();
  }
  report["plots"] = plots;
  report["report"] = (run / "report.json").string();
  std::ofstream(run / "report.json") << report.dump(2) << "\n";

  // The human summary (report.md and stderr/stdout).
  std::ostringstream md;
  md << "# fuzzyrl demo: " << o.plant << (o.quick ? " (quick)" : "") << "\n\n";
  md << "Run folder: " << run.string() << "\n\n";
  if (ib) {
    md << "| version | role | episodes | mean live return (" << plan.episode_steps << " steps) | model fitness |\n";
    md << "|---|---|---|---|---|\n";
  } else {
    md << "| version | role | episodes | mean live penalty (steps of " << plan.episode_steps << ") | success rate | model fitness |\n";
    md << "|---|---|---|---|---|---|\n";
  }
  for (const auto& v : versions) {
    md << "| " << v["version"] << " | " << v["role"].get<std::string>() << " | " << v["episodes"] << " | ";
    if (ib) {
      md << (v["mean_return"].is_number() ? fixed(v["mean_return"].get<double>(), 1) : "-") << " | ";
    } else {
      md << (v["mean_penalty"].is_number() ? fixed(v["mean_penalty"].get<double>(), 1) : "-") << " | "
         << (v["success_rate"].is_number() ? fixed(v["success_rate"].get<double>(), 2) : "-") << " | ";
    }
    md << (v.contains("model_fitness") ? fixed(v["model_fitness"].get<double>(), 2) : "-") << " |\n";
  }
  md << "\nSwaps: " << swaps << "\n";
  if (!shadow_runs.empty()) {
    md << "\nShadow runs (each candidate beside the active policy before it may act; differences in action units):\n\n"
       << "| version | in shadow | evaluations | mean abs diff | p99 abs diff | at limits | non-finite | exec p99 | verdict |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : shadow_runs) {
      md << "| " << r["version"] << " | " << fixed(r.value("seconds", 0.0), 1) << " s | " << r.value("cycles", 0) << " | "
         << fixed(r.value("diff_mean", 0.0), 2) << " | " << fixed(r.value("diff_p99", 0.0), 2) << " | "
         << fixed(100.0 * r.value("limit_share", 0.0), 0) << " % | " << r.value("nonfinite", 0) << " | "
         << fixed(r.value("exec_p99_us", 0.0), 1) << " us | "
         << (r.value("verdict", std::string()) == "passed" ? std::string("passed, promoted")
                                                            : r.value("verdict", std::string()) + ": " + r.value("reason", std::string()))
         << " |\n";
    }
  } else if (o.shadow) {
    md << "Shadow promotion: on, but no candidate ran in shadow (none was published while another version was active)\n";
  }
  if (const nlohmann::json g = report.contains("trainer") ? report["trainer"]["live_goal"] : nlohmann::json(nullptr); g.is_object()) {
    md << "Search until the goal holds: " << (g.value("met", false) ? "reached" : "NOT reached") << " (v" << g["version"].dump()
       << ": " << g["streak"].dump() << " of " << g["episodes"].dump() << " live episodes in a row held the goal; "
       << g["extra_rounds"].dump() << " rounds beyond the planned " << plan.rounds
       << (g.value("met_after_search_time", false) ? "; the streak ended after the search time" : "") << ")\n";
  }
  if (const nlohmann::json& l = report.contains("live_vs_hold") ? report["live_vs_hold"] : nlohmann::json(nullptr);
      l.is_object() && l["gain_percent"].is_number()) {
    auto side = [](const nlohmann::json& x) {
      return fixed(x["mean_return"].get<double>(), 1) + " +- " +
             (x["sd_return"].is_number() ? fixed(x["sd_return"].get<double>(), 1) : std::string("-")) + " over " +
             x["episodes"].dump() + " episodes";
    };
    md << "Live, final v" << l["final"]["version"] << " against the hold: " << side(l["final"]) << " against "
       << side(l["hold"]) << ", " << fixed(l["gain_percent"].get<double>(), 1) << " % better (target "
       << fixed(kIbLiveGainTarget, 0) << " % over at least " << kIbLiveMinEpisodes << " episodes each: "
       << (l["met"].get<bool>() ? "met" : "NOT met") << ")\n";
  }
  if (const nlohmann::json& a = report["final_after_search"]; a.is_object() && !ib) {
    md << "After the search: v" << a["version"] << " ran " << a["episodes"] << " more episodes, mean penalty "
       << fixed(a["mean_penalty"].get<double>(), 1) << ", reached and held the goal in " << fixed(100.0 * a["success_rate"].get<double>(), 0)
       << " %\n";
  }
  if (const nlohmann::json& t = report["final_real_test"]; t.is_object() && t.contains("penalty")) {
    md << "Final policy v" << t["version"] << " on the real plant from " << t["states"] << " test start states: ";
    if (ib) {
      md << "return " << fixed(t["return"].get<double>(), 1) << " over " << t["horizon"]
         << " steps from the reset state at setpoint " << fixed(kIbLiveSetpoint, 0) << " (hold "
         << fixed(t["hold_return"].get<double>(), 1) << ")\n";
    } else {
      md << "penalty " << fixed(t["penalty"].get<double>(), 1) << " (T = " << t["horizon"] << ", gamma "
         << t["gamma"].get<double>() << "), reached and held the goal from " << fixed(100.0 * t["success_rate"].get<double>(), 0) << " %\n";
    }
  }
  if (status) {
    md << "Controller: " << status->cycles() << " cycles, " << status->deadline_misses() << " deadline misses, lateness p50/p99/max "
       << fixed(status->lateness_p50_us(), 0) << "/" << fixed(status->lateness_p99_us(), 0) << "/"
       << fixed(status->lateness_max_us(), 0) << " us\n";
  }
  if (plant_summary.is_object()) {
    md << "Plant node: " << plant_summary["steps"] << " steps, " << plant_summary["deadline_misses"]
       << " deadline misses, step lateness p50/p99/max " << plant_summary["late_us"].value("p50", nlohmann::json(0)).dump()
       << "/" << plant_summary["late_us"].value("p99", nlohmann::json(0)).dump() << "/"
       << plant_summary["late_us"].value("max", nlohmann::json(0)).dump() << " us\n";
  }
  md << "Report: " << (run / "report.json").string() << "\n";
  for (const auto& p : plots) md << "Plot: " << p.get<std::string>() << "\n";
  if (!failure.empty()) md << "\nFAILED: " << failure << "\n";
  std::ofstream(run / "report.md") << md.str();
  if (o.json) {
    std::fprintf(stderr, "%s", md.str().c_str());
    std::printf("%s\n", report.dump().c_str());
  } else {
    std::printf("%s", md.str().c_str());
  }
  if (!failure.empty()) set_exit_code(1);
}

const Registrar kRegistrar{"demo", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "The main demo: plant, controller and trainer as processes; learn and hot-swap");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--plant", o->plant,
                  "cartpole or mountaincar (FPSRL on data recorded live) or ib (on a generated batch data set)")
      ->capture_default_str();
  cmd->add_option("--method", o->method,
                  "the search: fpsrl (cart-pole; IB: 2 rules per action on the first 2 PSO-P + AMIFS features of "
                  "each list) or fgprl (IB only: a Pareto front of rule trees)")
      ->capture_default_str();
  cmd->add_flag("--quick", o->quick, "a much smaller run (the test suite's)");
  cmd->add_option("--run-dir", o->run_dir, "run folder (default <runs root>/demo-<plant>-<UTC stamp>; runs root: FUZZYRL_RUNS or runs/)");
  cmd->add_option("--domain", o->domain, "DDS domain id (default: FUZZYRL_DOMAIN or 90)");
  cmd->add_option("--seed", o->seed, "master seed")->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  cmd->add_option("--aggregate-every", o->aggregate_every,
                  "cart-pole: the trainer retrains its model every N rounds on the exploration plus what the deployed "
                  "versions ran (data aggregation; 0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--states", o->states,
                  "start states of the trainer's model fitness (0: the plan's: cart-pole 50, quick 30; IB 10)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--horizon", o->horizon,
                  "rollout steps of the trainer's model fitness (0: the plan's: cart-pole 500, quick 200; IB 100)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--ib-starts", o->ib_starts,
                  "IB: the trainer's fitness start states: live (the benchmark's own reset at the live setpoint 50, "
                  "where every live episode starts), window (the paper's), reset (the data's reset rows, the paper's "
                  "ten setpoints) or mixed (half window, half reset)")
      ->capture_default_str()
      ->check(CLI::IsMember({"live", "window", "reset", "mixed"}));
  cmd->add_flag("--shadow,!--no-shadow", o->shadow,
                "each learned version runs in the controller's shadow slot (never acting) and is promoted only when "
                "it passes the shadow criteria")
      ->capture_default_str();
  add_shadow_criteria_options(cmd, o->shadow_criteria);
  cmd->add_option("--live-episodes", o->live_episodes,
                  "trainer live selection: reinstate an earlier version that ran better live, judged over this many "
                  "episodes each (0: off; default: the plan's, cart-pole off, IB 5)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--until-live-success", o->until_live_success,
                  "cart-pole: after the planned search the trainer searches on (within the run's time bound) until the "
                  "active version swung up and held the pole in this many live episodes in a row (default: 5, quick 2; 0: off)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--failure-penalty", o->failure_penalty,
                  "cart-pole: the trainer's model fitness charges this per start state not ending in the goal (beyond "
                  "the paper; default: 50, quick 0)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--extra-swarm", o->extra_swarm,
                  "cart-pole: the extra rounds (--until-live-success) run a fresh swarm or continue the planned one "
                  "(fresh or continue; default: continue)");
  cmd->add_option("--swarms", o->swarms,
                  "FPSRL: independent swarms that take the planned rounds in turn, the best deployed (the "
                  "trainer's --lineages; default: 2, cart-pole quick 1)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--goal-shaping", o->goal_shaping,
                  "cart-pole: the trainer's model fitness also charges this weight x the pole tip's distance cost for "
                  "every step outside the goal (beyond the paper; trainer run --goal-shaping; default: 0)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--json", o->json, "Print the report as one JSON object");
  cmd->callback([o] { run_demo(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
