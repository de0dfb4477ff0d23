// `fuzzyrl compare POLICY_A POLICY_B`: two policies from the same start states, on a
// world model or the real plant; per start state which one does better, and where.
//
// Both policies are scored by one FitnessEngine::evaluate() call (two policies, one
// state set), so every start state is the same for both (and on the real IB the same
// noise: common random numbers): a difference is the policies', not the draw's.
// F of each equals what `fuzzyrl evaluate` prints for it with the same options, and
// each per-state return what `evaluate --per-state` writes.
//
// Outputs: the summary and the per-state table on stdout (or one JSON object with
// --json); with --out DIR also DIR/compare.csv (the table), DIR/compare.json (the
// JSON object) and DIR/compare.png (tools/plots/compare_policies.py). A failed plot
// is reported on stderr and in compare.json; the other files stay.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "plants/registry.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/fitness_options.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/fitness/state_set.hpp"

namespace fuzzyrl::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  trainer::FitnessSetup setup = [] {
    trainer::FitnessSetup s;
    s.states = trainer::StateSet::kTest;
    return s;
  }();
  std::string policy_a;
  std::string policy_b;
  std::string out_dir;
  bool json = false;
  bool no_plot = false;
};

// Two returns closer than this (relative, at least 1e-9 absolute) are a tie. Equal
// outcomes need not be equal bits: on a model, a rollout absorbed at the data's edge
// has its known rest added in one sum, so two policies that never reach the goal can
// differ by 1e-15. The tolerance absorbs that rounding, never a different outcome.
constexpr double kTieTolerance = 1e-9;

enum class Winner { kA, kTie, kB };

Winner winner_of(double a, double b) {
  const double scale = std::max({1.0, std::abs(a), std::abs(b)});
  if (std::abs(a - b) <= kTieTolerance * scale) return Winner::kTie;
  return a > b ? Winner::kA : Winner::kB;
}

const char* winner_name(Winner w) { return w == Winner::kA ? "A" : w == Winner::kB ? "B" : "tie"; }

// One start state: where it started and how both rollouts went.
struct Row {
  int state = 0;
  std::vector<double> start;  // a goal plant's start state (cart-pole: theta, theta_dot, rho, rho_dot); IB: row, traj, step, p
  double ret_a = 0, ret_b = 0;
  bool held_a = false, held_b = false;
  Winner winner = Winner::kTie;
};

// Wins, ties and losses (of A) over a group of rows, with their mean difference.
struct Tally {
  int n = 0, a = 0, tie = 0, b = 0;
  double diff_sum = 0;
  void add(const Row& r) {
    ++n;
    (r.winner == Winner::kA ? a : r.winner == Winner::kB ? b : tie) += 1;
    diff_sum += r.ret_a - r.ret_b;
  }
  double mean_diff() const { return n > 0 ? diff_sum / n : 0.0; }
  nlohmann::json json() const {
    return {{"states", n}, {"a_wins", a}, {"ties", tie}, {"b_wins", b}, {"mean_difference", mean_diff()}};
  }
};

// Where: the cart-pole's start angle in three bands (the pole near upright, sideways,
// near hanging), the IB's setpoint p of the start row (each value, or bands of 20 when
// the data set has many); other plants are not grouped.
struct Group {
  std::string name;
  Tally tally;
};

std::vector<Group> group_rows(const std::vector<Row>& rows, bool cart, bool by_angle) {
  std::vector<Group> groups;
  if (cart && !by_angle) return groups;
  if (cart) {
    groups = {{"near upright (|theta| < pi/3)", {}}, {"sideways (pi/3 <= |theta| < 2pi/3)", {}},
              {"near hanging (|theta| >= 2pi/3)", {}}};
    for (const Row& r : rows) {
      const double t = std::abs(r.start[0]);
      groups[t < std::numbers::pi / 3 ? 0 : t < 2 * std::numbers::pi / 3 ? 1 : 2].tally.add(r);
    }
    return groups;
  }
  if (rows.empty() || rows[0].start.size() < 4) return groups;  // no p column in the data
  std::map<double, Tally> by_p;
  for (const Row& r : rows) by_p[r.start[3]].add(r);
  if (by_p.size() <= 10) {
    for (const auto& [p, t] : by_p) {
      char name[48];
      std::snprintf(name, sizeof name, "setpoint p = %g", p);
      groups.push_back({name, t});
    }
    return groups;
  }
  for (int lo = 0; lo < 100; lo += 20) {
    char name[48];
    std::snprintf(name, sizeof name, "setpoint %d <= p < %d", lo, lo + 20);
    groups.push_back({name, {}});
  }
  for (const Row& r : rows) groups[static_cast<std::size_t>(std::clamp(static_cast<int>(r.start[3] / 20), 0, 4))].tally.add(r);
  std::erase_if(groups, [](const Group& g) { return g.tally.n == 0; });
  return groups;
}

// The start columns: a goal plant's state variables, or where an IB start row is.
std::vector<std::string> start_columns(const std::string& plant, bool cart) {
  return cart ? plants::shared_plant(plant).full_state_names() : std::vector<std::string>{"row", "traj", "step", "p"};
}

// The policy file, checked against the plant; every failure names the file.
policy::Policy load_policy(const std::string& path) {
  try {
    return policy::read_policy_file(path);
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
}

// Where each IB start state comes from in the data set (row, its trajectory and step,
// the setpoint p), in the engine's order (ib_start_rows, as make_fitness_engine uses).
std::vector<std::vector<double>> ib_starts_of(const trainer::FitnessSetup& setup) {
  if (setup.ib_starts == trainer::IbStarts::kLive) {  // the benchmark's own resets: no row, step 0
    return std::vector<std::vector<double>>(static_cast<std::size_t>(setup.n_states), {-1.0, -1.0, 0.0, setup.ib_setpoint});
  }
  const plants::Dataset& data = *setup.data;
  const std::vector<std::size_t> rows =
      trainer::ib_start_rows(data, setup.n_states, setup.seed, setup.states == trainer::StateSet::kTest, setup.ib_starts);
  const int traj = data.column("traj"), step = data.column("step"), p = data.column("p");
  std::vector<std::vector<double>> out;
  for (std::size_t r : rows) {
    std::vector<double> v{static_cast<double>(r), traj >= 0 ? data.at(r, traj) : -1.0, step >= 0 ? data.at(r, step) : -1.0};
    if (p >= 0) v.push_back(data.at(r, p));
    out.push_back(std::move(v));
  }
  return out;
}

void write_csv(const fs::path& path, const std::vector<Row>& rows, const std::vector<std::string>& cols, bool cart) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw UserError("--out: cannot write '" + path.string() + "'");
  out << "state";
  const std::size_t n_start = rows.empty() ? cols.size() : rows[0].start.size();
  for (std::size_t k = 0; k < n_start; ++k) out << ',' << cols[k];
  out << ",return_a,return_b,difference" << (cart ? ",held_a,held_b" : "") << ",winner\n";
  out.precision(10);
  for (const Row& r : rows) {
    out << r.state;
    for (double v : r.start) out << ',' << v;
    out << ',' << r.ret_a << ',' << r.ret_b << ',' << r.ret_a - r.ret_b;
    if (cart) out << ',' << static_cast<int>(r.held_a) << ',' << static_cast<int>(r.held_b);
    out << ',' << winner_name(r.winner) << '\n';
  }
  if (!out) throw UserError("--out: writing '" + path.string() + "' failed");
}

void print_text(const nlohmann::json& j, const std::vector<Row>& rows, const std::vector<Group>& groups,
                const std::vector<std::string>& cols, bool cart) {
  const auto& a = j["a"];
  const auto& b = j["b"];
  const std::string source = j["source"] == "real" ? std::string("the real plant") : j["model"].get<std::string>();
  std::printf("compare on %s, %s, T = %d, gamma = %g\n", source.c_str(),
              trainer::state_set_text(j["state_set"]).c_str(), j["horizon"].get<int>(), j["gamma"].get<double>());
  for (const auto* p : {&a, &b}) {
    std::printf("  %s  %s: F = %.6g, penalty %.6g", p == &a ? "A" : "B", (*p)["policy"].get<std::string>().c_str(),
                (*p)["fitness"].get<double>(), (*p)["penalty"].get<double>());
    if (cart) std::printf(", success %.1f%%", 100.0 * (*p)["success_rate"].get<double>());
    std::printf("\n");
  }
  const auto& s = j["per_state"];
  std::printf("  per start state (return A - return B): A wins %d, ties %d, B wins %d of %d; mean difference %+.6g "
              "(= F_A - F_B)\n",
              s["a_wins"].get<int>(), s["ties"].get<int>(), s["b_wins"].get<int>(), s["states"].get<int>(),
              s["mean_difference"].get<double>());
  if (cart) {
    const auto& h = j["held"];
    std::printf("  held at the end: both %d, A only %d, B only %d, neither %d\n", h["both"].get<int>(),
                h["a_only"].get<int>(), h["b_only"].get<int>(), h["neither"].get<int>());
  }
  if (!groups.empty()) {
    std::printf("  where (%s):\n", cart ? "the start angle" : "the start row's setpoint");  // only those two group
    for (const Group& g : groups) {
      std::printf("    %-36s %3d states: A wins %3d, ties %3d, B wins %3d, mean difference %+.4g\n", g.name.c_str(),
                  g.tally.n, g.tally.a, g.tally.tie, g.tally.b, g.tally.mean_diff());
    }
  }
  std::printf("\n%5s", "state");
  const std::size_t n_start = rows.empty() ? 0 : rows[0].start.size();
  for (std::size_t k = 0; k < n_start; ++k) std::printf(" %9s", cols[k].c_str());
  std::printf(" %11s %11s %11s%s %6s\n", "return_A", "return_B", "difference", cart ? " held_A held_B" : "", "winner");
  for (const Row& r : rows) {
    std::printf("%5d", r.state);
    for (std::size_t k = 0; k < n_start; ++k) {
      if (cart || k == 3) {
        std::printf(" %9.4f", r.start[k]);
      } else {
        std::printf(" %9.0f", r.start[k]);
      }
    }
    std::printf(" %11.4f %11.4f %+11.4f", r.ret_a, r.ret_b, r.ret_a - r.ret_b);
    if (cart) std::printf(" %6d %6d", static_cast<int>(r.held_a), static_cast<int>(r.held_b));
    std::printf(" %6s\n", winner_name(r.winner));
  }
}

// Runs the plot script on DIR (it reads compare.csv and compare.json, writes
// compare.png); "" on success, else the reason.
std::string plot(const fs::path& dir) {
  const fs::path script = fs::path(FUZZYRL_SOURCE_DIR) / "tools" / "plots" / "compare_policies.py";
  const fs::path log = dir / "plot.log";
  std::error_code ec;
  fs::remove(dir / "compare.png", ec);  // a failed plot leaves no stale picture behind
  const std::string cmd = "timeout 60 /usr/bin/python3 '" + script.string() + "' '" + dir.string() + "' > '" +
                          log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !fs::exists(dir / "compare.png")) return "the plot script failed, see " + log.string();
  return "";
}

void run(Options o) {
  if (o.setup.real && !o.setup.model_path.empty()) throw UserError("give one of --model MODEL.json and --real, not both");
  if (o.setup.model_path.empty()) o.setup.real = true;  // the default: the real plant
  // The plant: both policies name it; --plant, when given, must agree.
  const policy::Policy pol_a = load_policy(o.policy_a);
  const policy::Policy pol_b = load_policy(o.policy_b);
  if (pol_a.plant != pol_b.plant) {
    throw UserError("the policies are for different plants: " + o.policy_a + " is for '" + pol_a.plant + "', " +
                    o.policy_b + " for '" + pol_b.plant + "'; compare scores two policies of one plant");
  }
  if (!o.setup.plant.empty() && o.setup.plant != pol_a.plant) {
    throw UserError("--plant " + o.setup.plant + ": both policies are for plant '" + pol_a.plant + "'");
  }
  o.setup.plant = pol_a.plant;
  const policy::PlantSpec* spec = policy::find_plant_spec(o.setup.plant);
  if (spec == nullptr) throw UserError(o.policy_a + ": plant '" + o.setup.plant + "' is not one of " + plants::known_plant_names());
  // "cart": a goal plant that draws its own start states (cart-pole, mountain car): the
  // rows show the start state and whether each rollout held the goal. Else the IB's
  // data-set rows.
  const plants::PlantInfo& info = plants::plant_info(o.setup.plant);
  const bool cart = info.has_goal && info.evaluation_starts == plants::StartStates::kPlantReset;
  const std::vector<std::string> cols = start_columns(o.setup.plant, cart);
  const bool by_angle = !cols.empty() && cols.front() == "theta";
  if (!cart && o.setup.data_path.empty() && o.setup.ib_starts != trainer::IbStarts::kLive) {
    throw UserError("--data: the IB draws its start states from a data set (or give --ib-starts live)");
  }
  policy::CompiledPolicy compiled_a, compiled_b;
  try {
    compiled_a = policy::CompiledPolicy::compile(pol_a, *spec);
  } catch (const std::exception& e) {
    throw UserError(o.policy_a + ": " + e.what());
  }
  try {
    compiled_b = policy::CompiledPolicy::compile(pol_b, *spec);
  } catch (const std::exception& e) {
    throw UserError(o.policy_b + ": " + e.what());
  }
  // The output folder before the rollouts, so a bad path fails before the work.
  const fs::path out_dir = o.out_dir;
  if (!o.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir)) throw UserError("--out: cannot create the folder '" + o.out_dir + "'");
  }

  // The IB data set is read once: the engine takes its rows, the table names them.
  std::unique_ptr<trainer::FitnessEngine> engine;
  trainer::ResolvedSetup res;
  std::vector<std::vector<double>> starts;
  try {
    if (!cart && (o.setup.ib_starts != trainer::IbStarts::kLive || !o.setup.data_path.empty())) {
      o.setup.data = std::make_shared<const plants::Dataset>(plants::read_dataset(o.setup.data_path));
    }
    res = trainer::resolve(o.setup);
    engine = trainer::make_fitness_engine(o.setup);
    if (cart) {
      const std::vector<double> flat = trainer::reset_start_states(o.setup.plant, res.n_states, o.setup.seed, o.setup.states == trainer::StateSet::kTest);
      const auto size = static_cast<std::ptrdiff_t>(cols.size());
      for (int s = 0; s < res.n_states; ++s) starts.emplace_back(flat.begin() + s * size, flat.begin() + (s + 1) * size);
    } else {
      starts = ib_starts_of(o.setup);
    }
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(e.what());
  }
  std::fprintf(stderr, "compare: %d start states x 2 policies, T = %d, on %s\n", res.n_states, res.horizon,
               o.setup.real ? "the real plant" : o.setup.model_path.c_str());

  // Both policies in one evaluate(): the same start states (and real-IB noise).
  const policy::CompiledPolicy* policies[2] = {&compiled_a, &compiled_b};
  trainer::FitnessResult results[2];
  engine->evaluate(std::span<const policy::CompiledPolicy* const>(policies, 2), std::span<trainer::FitnessResult>(results, 2));
  const auto returns = engine->rollout_returns();
  const auto success = engine->rollout_success();
  const auto n = static_cast<std::size_t>(res.n_states);

  std::vector<Row> rows;
  Tally all;
  int both = 0, a_only = 0, b_only = 0, neither = 0;
  for (std::size_t s = 0; s < n; ++s) {
    Row r;
    r.state = static_cast<int>(s);
    r.start = starts[s];
    r.ret_a = returns[s];
    r.ret_b = returns[n + s];
    r.held_a = success[s] != 0;
    r.held_b = success[n + s] != 0;
    r.winner = winner_of(r.ret_a, r.ret_b);
    all.add(r);
    (r.held_a ? (r.held_b ? both : a_only) : (r.held_b ? b_only : neither)) += 1;
    rows.push_back(std::move(r));
  }
  const std::vector<Group> groups = group_rows(rows, cart, by_angle);

  trainer::FitnessSetup scored = o.setup;  // the states as scored
  scored.n_states = res.n_states;
  auto policy_json = [&](const std::string& path, const trainer::FitnessResult& r) {
    nlohmann::json j{{"policy", path}, {"fitness", r.fitness}, {"penalty", -r.fitness}};
    if (cart) j["success_rate"] = r.success_rate;
    return j;
  };
  nlohmann::json j{{"plant", o.setup.plant},
                   {"source", o.setup.real ? "real" : "model"},
                   {"state_set", trainer::state_set_json(scored)},
                   {"horizon", res.horizon},
                   {"gamma", res.gamma},
                   {"a", policy_json(o.policy_a, results[0])},
                   {"b", policy_json(o.policy_b, results[1])},
                   {"per_state", all.json()},
                   {"tie_tolerance", kTieTolerance}};
  if (!o.setup.real) j["model"] = o.setup.model_path;
  if (!cart) j["data"] = o.setup.data_path;
  if (cart) j["held"] = {{"both", both}, {"a_only", a_only}, {"b_only", b_only}, {"neither", neither}};
  nlohmann::json where = nlohmann::json::array();
  for (const Group& g : groups) {
    nlohmann::json gj = g.tally.json();
    gj["where"] = g.name;
    where.push_back(gj);
  }
  j["where"] = where;
  nlohmann::json table = nlohmann::json::array();
  for (const Row& r : rows) {
    nlohmann::json start = nlohmann::json::object();
    for (std::size_t k = 0; k < r.start.size(); ++k) start[cols[k]] = r.start[k];
    nlohmann::json row{{"state", r.state},        {"start", start},
                       {"return_a", r.ret_a},     {"return_b", r.ret_b},
                       {"difference", r.ret_a - r.ret_b}, {"winner", winner_name(r.winner)}};
    if (cart) {
      row["held_a"] = r.held_a;
      row["held_b"] = r.held_b;
    }
    table.push_back(row);
  }
  j["rows"] = table;

  if (!o.out_dir.empty()) {
    write_csv(out_dir / "compare.csv", rows, cols, cart);
    nlohmann::json files{{"csv", (out_dir / "compare.csv").string()}, {"json", (out_dir / "compare.json").string()}};
    j["files"] = files;
    // compare.json first (the plot script reads it for its title), then again with the plot's outcome.
    auto write_json = [&] {
      std::ofstream f(out_dir / "compare.json", std::ios::binary | std::ios::trunc);
      f << j.dump(1) << "\n";
      if (!f) throw UserError("--out: writing '" + (out_dir / "compare.json").string() + "' failed");
    };
    write_json();
    if (!o.no_plot) {
      const std::string err = plot(out_dir);
      if (err.empty()) {
        j["files"]["png"] = (out_dir / "compare.png").string();
      } else {
        j["plot_error"] = err;
        std::fprintf(stderr, "compare: %s (the CSV and JSON are written)\n", err.c_str());
      }
      write_json();
    }
    std::fprintf(stderr, "compare: wrote %s\n", out_dir.c_str());
  }
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    print_text(j, rows, groups, cols, cart);
  }
}

const Registrar kRegistrar{"compare", [](CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare", "Two policies from the same start states: F of each, per state which one does better, and where");
  auto o = std::make_shared<Options>();
  cmd->add_option("policy_a", o->policy_a, "Policy A (JSON policy file)")->required();
  cmd->add_option("policy_b", o->policy_b, "Policy B (JSON policy file, same plant)")->required();
  add_enum_option(cmd, "--states", o->setup.states, trainer::parse_state_set, trainer::state_set_name,
                  "Start-state set: test (default, as evaluate) or train");
  cmd->add_flag("--real", o->setup.real, "Rollouts through the real plant library (the default)");
  cmd->add_option("--model", o->setup.model_path, "World model file: rollouts through the model instead");
  cmd->add_option("--plant", o->setup.plant, "cartpole, ib or mountaincar (default: the plant the policies name; must agree)");
  add_fitness_setup_options(cmd, o->setup);
  cmd->add_option("--out", o->out_dir,
                  "Folder for compare.csv (the per-state table), compare.json (the --json object) and compare.png "
                  "(the plot); without it only stdout");
  cmd->add_flag("--no-plot", o->no_plot, "With --out: skip compare.png");
  cmd->add_flag("--json", o->json, "Print one JSON object (summary and per-state rows)");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace fuzzyrl::cli
