// `fuzzyrl plant trace`: step a plant through a file of actions, or under a policy,
// and print the state reached after every step, so anyone can compare the plant with
// their own model or look at a policy's closed loop offline.
//   fuzzyrl plant trace --plant cartpole --init THETA,THETA_DOT,RHO,RHO_DOT --actions FILE.csv
//   fuzzyrl plant trace --plant cartpole --init 3.14159,0,0,0 --policy POLICY.json --steps 500
// --actions: one action per line (comma-separated if the plant has several action
// dimensions); blank lines are skipped; an optional first line naming the actions
// (e.g. "force") is a header. Output (stdout, or --out): a header naming the
// observation columns, then one observation per line, in the shortest form that
// round-trips. The whole input is checked before anything is printed; a malformed
// line or a NaN/inf action is refused with its line number and exit code 2.
// --policy (with --steps, instead of --actions): the policy computes each action from
// the observations, as the controller would (tools/cli/plant_trace.hpp); the output
// adds the plant time t first and the action columns last.
#include <charconv>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "hil/rollout.hpp"
#include "plants/plant.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/plant_trace.hpp"

namespace fuzzyrl::cli {
namespace {

struct TraceOptions {
  std::string plant;
  std::string init;
  std::string actions;
  std::string policy;
  std::uint64_t steps = 0;
  std::string out;
  std::uint64_t seed = 1;
};

// Enough for any episode (the IB's longest runs are 1000s of steps); bounds the memory.
constexpr std::uint64_t kMaxPolicySteps = 1000000;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// Parses one number; `where` prefixes the error ("--init entry 2", "FILE:3").
// NaN and inf parse (the plant refuses them with its own status).
double parse_number(std::string_view field, const std::string& where) {
  if (field.empty()) throw UserError(where + ": empty value");
  std::string_view digits = field.front() == '+' ? field.substr(1) : field;
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    throw UserError(where + ": '" + std::string(field) + "' is not a number");
  }
  return value;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

struct ActionLine {
  std::size_t line;
  std::vector<double> values;
};

// Reads every action line of `path`, checking its shape.
std::vector<ActionLine> read_actions(const std::string& path, const plants::Plant& plant) {
  std::ifstream in(path);
  if (!in) throw UserError("--actions: cannot open '" + path + "'");
  const std::size_t dims = plant.action_names().size();
  const std::string header = join(plant.action_names());
  std::vector<ActionLine> actions;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    const std::string_view text = trim(line);
    if (text.empty()) continue;
    if (actions.empty() && text == header) continue;  // optional header
    const auto fields = split(text);
    const std::string where = path + ":" + std::to_string(line_no);
    if (fields.size() != dims) {
      throw UserError(where + ": expected " + std::to_string(dims) + " value(s) (" + header + "), got " +
                      std::to_string(fields.size()));
    }
    ActionLine action{line_no, {}};
    for (std::size_t d = 0; d < dims; ++d) {
      action.values.push_back(parse_number(fields[d], where + ": " + plant.action_names()[d]));
    }
    actions.push_back(std::move(action));
  }
  return actions;
}

void set_initial_state(const plants::Plant& plant, plants::PlantState& state, const TraceOptions& o) {
  if (o.init.empty()) {
    plant.reset(state, o.seed);
    return;
  }
  const auto fields = split(o.init);
  const auto names = plant.full_state_names();
  if (fields.size() != names.size()) {
    throw UserError("--init: expected " + std::to_string(names.size()) + " values (" + join(names) + "), got " +
                    std::to_string(fields.size()));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < fields.size(); ++i) values.push_back(parse_number(fields[i], "--init: " + names[i]));
  try {
    plant.set_full_state(state, values, o.seed);
  } catch (const std::invalid_argument& e) {
    throw UserError(std::string("--init: ") + e.what());
  }
}

void append_row(std::string& out, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out.push_back(',');
    char buffer[32];
    const auto res = std::to_chars(buffer, buffer + sizeof buffer, values[i]);
    out.append(buffer, res.ptr);
  }
  out.push_back('\n');
}

std::unique_ptr<plants::Plant> make_plant_option(const std::string& name) {
  try {
    return plants::make_plant(name);
  } catch (const std::invalid_argument& e) {
    throw UserError(std::string("--plant: ") + e.what());
  }
}

// The states after each action of the file (no time or action columns: the
// format this command has always printed).
std::string actions_trace_csv(const plants::Plant& plant, plants::PlantState& state, const TraceOptions& o,
                              std::size_t& steps) {
  const std::vector<ActionLine> actions = read_actions(o.actions, plant);
  steps = actions.size();
  std::string csv = join(plant.observation_names()) + "\n";
  std::vector<double> observation(plant.observation_names().size());
  for (const ActionLine& action : actions) {
    const plants::StepResult result = plant.step(state, action.values, observation);
    if (result.status == plants::StepStatus::kInvalidAction) {
      throw UserError(o.actions + ":" + std::to_string(action.line) +
                      ": action is NaN or infinite: refused (no state printed)");
    }
    append_row(csv, observation);
  }
  return csv;
}

void check_source_options(const TraceOptions& o) {
  if (o.actions.empty() == o.policy.empty()) {
    throw UserError(o.actions.empty() ? "give --actions FILE.csv or --policy POLICY.json (with --steps N)"
                                      : "--actions and --policy exclude each other: give one");
  }
  if (!o.actions.empty() && o.steps != 0) {
    throw UserError("--steps goes with --policy (with --actions the file's lines are the steps)");
  }
  if (!o.policy.empty() && (o.steps == 0 || o.steps > kMaxPolicySteps)) {
    throw UserError("--policy needs --steps N with N in 1.." + std::to_string(kMaxPolicySteps) +
                    (o.steps == 0 ? std::string(" (not given or 0)") : ", got " + std::to_string(o.steps)));
  }
}

void run(const TraceOptions& o) {
  check_source_options(o);
  const std::unique_ptr<plants::Plant> plant = make_plant_option(o.plant);
  std::string csv;
  std::size_t steps = 0;
  if (o.policy.empty()) {
    auto state = plant->make_state();
    set_initial_state(*plant, *state, o);
    csv = actions_trace_csv(*plant, *state, o, steps);
  } else {
    // --init is checked here, with this command's messages, and handed on as a full state.
    std::vector<double> init;
    if (!o.init.empty()) {
      auto state = plant->make_state();
      set_initial_state(*plant, *state, o);
      init.resize(plant->full_state_size());
      plant->get_full_state(*state, init);
    }
    policy::Policy pol;
    try {
      pol = policy::read_policy_file(o.policy);
    } catch (const std::exception& e) {
      throw UserError(std::string("--policy: ") + e.what());
    }
    csv = policy_trace_csv(o.plant, init, pol, o.steps, o.seed);
    steps = o.steps;
  }
  if (o.out.empty()) {
    std::fwrite(csv.data(), 1, csv.size(), stdout);
  } else {
    std::ofstream out(o.out, std::ios::binary | std::ios::trunc);
    out << csv;
    if (!out) throw UserError("--out: cannot write '" + o.out + "'");
  }
  std::fprintf(stderr, "plant trace %s: %zu steps%s\n", o.plant.c_str(), steps,
               o.policy.empty() ? "" : (" under " + o.policy).c_str());
}

// The `plant` command group is shared (hil's `plant run` lives in it too): look it
// up, create it only if no other file has yet.
CLI::App* plant_group(CLI::App& app) {
  try {
    return app.get_subcommand("plant");
  } catch (const CLI::OptionNotFound&) {
    auto* group = app.add_subcommand("plant", "Plant commands");
    group->require_subcommand(1);
    return group;
  }
}

const Registrar kRegistrar{"plant~trace", [](CLI::App& app) {
  auto* cmd = plant_group(app)->add_subcommand("trace", "Step a plant through a CSV of actions, or under a policy; print the state after each step");
  auto o = std::make_shared<TraceOptions>();
  cmd->add_option("--plant", o->plant, "cartpole, ib or mountaincar")->required();
  cmd->add_option("--init", o->init,
                  "Initial full state, comma-separated (cartpole: THETA,THETA_DOT,RHO,RHO_DOT); default: reset from --seed");
  cmd->add_option("--actions", o->actions, "CSV file, one action per line");
  cmd->add_option("--policy", o->policy,
                  "Policy file (fuzzyrl.policy) that computes the actions instead; prints t, the states and the actions");
  cmd->add_option("--steps", o->steps, "Steps to run under --policy");
  cmd->add_option("--out", o->out, "Write the states here instead of stdout");
  cmd->add_option("--seed", o->seed, "Seed for the reset when --init is not given");
  cmd->callback([o] { run(*o); });
}};

}  // namespace

std::string policy_trace_csv(const std::string& plant_name, const std::vector<double>& init,
                             const policy::Policy& policy, std::uint64_t steps, std::uint64_t seed) {
  const std::unique_ptr<plants::Plant> plant = make_plant_option(plant_name);
  hil::RolloutSpec spec;
  spec.plant.name = plant_name;
  spec.seed = seed;
  if (!init.empty()) spec.start_states = {init};
  spec.steps = steps;
  spec.episodes = 1;
  std::vector<hil::StepRecord> records;
  try {
    records = hil::reference_rollout(spec, policy);
  } catch (const policy::ValidationError& e) {
    throw UserError(std::string("--policy: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw UserError(std::string("--init: ") + e.what());
  }
  std::string csv = "t," + join(plant->observation_names()) + "," + join(plant->action_names()) + "\n";
  std::vector<double> row;
  for (const hil::StepRecord& r : records) {
    row.assign(1, static_cast<double>(r.step) * plant->control_period());
    row.insert(row.end(), r.obs.begin(), r.obs.end());
    row.insert(row.end(), r.action.begin(), r.action.end());
    append_row(csv, row);
  }
  return csv;
}

}  // namespace fuzzyrl::cli
