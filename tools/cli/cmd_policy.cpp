// `fuzzyrl policy ...`: read, check, render, export, evaluate and generate policy files.
//   show FILE [--member C] [--json]         the rules as an engineer reads them (C: a front's member)
//   validate FILE [--plant P] [--json]      exit 1 (with the reason) if invalid
//   export --format fll|fcl FILE [--out F]  fuzzylite FLL or IEC 61131-7 FCL
//   eval FILE --input states.csv [--out F]  actions per CSV row (header = input names)
//   random --plant P [--seed S] ...         a seeded random policy (for tests, demos)
//   publish FILE [--shadow [--promote]]     to the running controller (cmd_controller.cpp)
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_controller/policy/bounded_json.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/export.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "rt_controller/policy/render.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/deploy.hpp"
#include "trainer/fitness/state_set.hpp"

namespace fuzzyrl::cli {
namespace {

using namespace fuzzyrl::policy;

// An FGPRL front file (`fuzzyrl fgprl --out`, format "fuzzyrl.fgprl_front") holds one
// policy per member, named by its complexity. nullopt for any other file.
std::optional<nlohmann::json> read_front(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > Limits{}.max_file_bytes) return std::nullopt;  // read_policy_file() names the problem
  std::ostringstream text;
  try {
    std::ifstream in = open_input_file(path, std::ios::binary);
    text << in.rdbuf();
  } catch (const std::exception&) {
    return std::nullopt;  // read_policy_file() names the problem
  }
  try {
    nlohmann::json j = parse_bounded_json(text.str());
    if (j.is_object() && j.value("format", "") == "fuzzyrl.fgprl_front" && j.contains("members")) return j;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

std::string member_list(const nlohmann::json& front) {
  std::string list;
  if (front.contains("model_states") && front.contains("real_states")) {
    list += "\n  (model fitness on " + trainer::state_set_text(front["model_states"]) + ", real fitness on " +
            trainer::state_set_text(front["real_states"]) + ")";
  }
  for (const auto& m : front["members"]) {
    char line[160];
    std::snprintf(line, sizeof line, "\n  --member %d   model fitness %.2f, real fitness %.2f", m.value("complexity", -1),
                  m.value("model_fitness", 0.0), m.value("real_fitness", 0.0));
    list += line;
  }
  return list;
}

// A policy file, or with `member` >= 0 the member of that complexity of a front file,
// read and validated against the plant it names; errors become UserError.
Policy load(const std::string& path, int member = -1) {
  if (const auto front = read_front(path)) {
    if (member < 0) {
      throw UserError(path + " is an FGPRL front of " + std::to_string((*front)["members"].size()) +
                      " members; pick one by its complexity:" + member_list(*front));
    }
    for (const auto& m : (*front)["members"]) {
      if (m.value("complexity", -1) != member || !m.contains("policy")) continue;
      try {
        return parse_policy(m["policy"].dump());
      } catch (const ValidationError& e) {
        throw UserError(path + ": member " + std::to_string(member) + ": " + e.what());
      }
    }
    throw UserError(path + ": no member of complexity " + std::to_string(member) + "; the members:" + member_list(*front));
  }
  if (member >= 0) throw UserError("--member: " + path + " is a policy file, not an FGPRL front");
  try {
    return read_policy_file(path);
  } catch (const ValidationError& e) {
    throw UserError(e.what());
  }
}

void add_member_option(CLI::App* cmd, int& member) {
  cmd->add_option("--member", member,
                  "with an FGPRL front file (fuzzyrl fgprl --out): the member of this complexity (without it the "
                  "members are listed)");
}

const PlantSpec& spec_of(const Policy& policy) { return *find_plant_spec(policy.plant); }

// Writes `text` to `path`, or to stdout when path is empty.
void emit(const std::string& text, const std::string& path) {
  if (path.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw UserError(path + ": cannot open for writing");
  out << text;
  if (!out) throw UserError(path + ": write failed");
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

void add_show(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("show", "Print the rules as an engineer reads them, complexity, inputs used");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto member = std::make_shared<int>(-1);
  auto render = std::make_shared<RenderOptions>();
  cmd->add_option("file", *file, "Policy file (JSON), or an FGPRL front file with --member")->required();
  add_member_option(cmd, *member);
  cmd->add_flag("--short", render->drop_any,
                "Drop the conditions marked \"any\" (sigma wider than the input's range): the same policy, shorter");
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([file, json, member, render] {
    const Policy policy = load(*file, *member);
    const std::string text =
        *json ? render_json(policy, spec_of(policy)) + "\n" : render_text(policy, spec_of(policy), *render);
    emit(text, "");
  });
}

// Validation is the result here, not an error: print it and exit 1 when invalid.
void add_validate(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("validate", "Check a policy file; exit 1 with the reason if it is invalid");
  auto file = std::make_shared<std::string>();
  auto plant = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto member = std::make_shared<int>(-1);
  cmd->add_option("file", *file, "Policy file (JSON), or an FGPRL front file with --member")->required();
  cmd->add_option("--plant", *plant, "Plant the policy must be for (cartpole, ib)");
  add_member_option(cmd, *member);
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([file, plant, json, member] {
    nlohmann::ordered_json result{{"file", *file}};
    if (*member >= 0) result["member"] = *member;
    std::string error;
    try {
      // A front member is read as the member's policy; a front file without --member
      // is a usage error (exit 2, the members listed), not an invalid policy.
      const Policy policy = *member >= 0 || read_front(*file) ? load(*file, *member) : read_policy_file(*file);
      if (!plant->empty() && policy.plant != *plant) {
        error = "plant: policy is for plant '" + policy.plant + "', expected '" + *plant + "'";
      } else {
        result["plant"] = policy.plant;
        result["version"] = policy.version;
        result["complexity"] = complexity(policy);
        result["inputs_used"] = used_input_names(policy, spec_of(policy));
      }
    } catch (const ValidationError& e) {
      error = e.what();
    }
    result["valid"] = error.empty();
    if (!error.empty()) result["error"] = error;
    if (*json) {
      std::printf("%s\n", result.dump().c_str());
    } else if (error.empty()) {
      std::printf("%s: valid %s policy, complexity %d\n", file->c_str(), result["plant"].get<std::string>().c_str(),
                  result["complexity"].get<int>());
    } else {
      std::printf("%s: invalid: %s\n", file->c_str(), error.c_str());
    }
    if (!error.empty()) set_exit_code(1);
  });
}

void add_export(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("export", "Export to fuzzylite FLL or IEC 61131-7 FCL");
  auto file = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<ExportOptions>();
  auto exact = std::make_shared<bool>(false);
  auto member = std::make_shared<int>(-1);
  cmd->add_option("file", *file, "Policy file (JSON), or an FGPRL front file with --member")->required();
  add_member_option(cmd, *member);
  cmd->add_option("--format", *format, "fll or fcl")->required();
  cmd->add_option("--out", *out, "Output file (default: stdout)");
  cmd->add_option("--fcl-points", options->fcl_points, "FCL: points per sampled Gaussian (default 201)")
      ->check(CLI::Range(3, 100000));
  cmd->add_option("--range-sigmas", options->range_sigmas, "Input ranges: centres +- this many sigma (default 4)");
  cmd->add_flag("--exact-weights", *exact,
                "Give every rule the weight 2^900 (cancels in the average) so fuzzylite keeps rules "
                "whose activation is below its 1e-6 tolerance");
  cmd->callback([file, format, out, options, exact, member] {
    if (*format != "fll" && *format != "fcl") throw UserError("--format: expected fll or fcl, got '" + *format + "'");
    if (options->fcl_points < 3) throw UserError("--fcl-points: need at least 3, got " + std::to_string(options->fcl_points));
    if (!(options->range_sigmas > 0)) throw UserError("--range-sigmas: must be > 0");
    if (*exact) options->rule_weight = kExactRuleWeight;
    const Policy policy = load(*file, *member);
    emit(*format == "fll" ? export_fll(policy, spec_of(policy), *options) : export_fcl(policy, spec_of(policy), *options),
         *out);
  });
}

// A CSV of states: header of plant input names (or the IB alias "p"), one state per row.
struct StateTable {
  std::vector<int> columns;    // spec index of each CSV column
  std::vector<double> states;  // row-major, input_count() per row (unread inputs 0)
  std::size_t rows = 0;
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) {
    const auto begin = field.find_first_not_of(" \t\r");
    const auto end = field.find_last_not_of(" \t\r");
    fields.push_back(begin == std::string::npos ? "" : field.substr(begin, end - begin + 1));
  }
  return fields;
}

StateTable read_states(const std::string& path, const PlantSpec& spec, const CompiledPolicy& compiled) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": cannot open");
  StateTable table;
  std::string line;
  if (!std::getline(in, line)) throw UserError(path + ": empty file (expected a header of input names)");
  for (const std::string& name : split_csv(line)) {
    const int index = spec.input_index(name);
    if (index < 0) throw UserError(path + ":1: column '" + name + "' is not an input of plant '" + spec.name + "'");
    table.columns.push_back(index);
  }
  for (int used : compiled.used_inputs()) {
    if (std::find(table.columns.begin(), table.columns.end(), used) == table.columns.end()) {
      throw UserError(path + ":1: no column for input '" + spec.inputs[static_cast<std::size_t>(used)] +
                      "', which the policy reads");
    }
  }
  for (std::size_t line_no = 2; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> fields = split_csv(line);
    if (fields.size() != table.columns.size()) {
      throw UserError(path + ":" + std::to_string(line_no) + ": " + std::to_string(fields.size()) + " fields, header has " +
                      std::to_string(table.columns.size()));
    }
    table.states.resize(table.states.size() + spec.inputs.size(), 0.0);
    double* row = table.states.data() + table.rows * spec.inputs.size();
    for (std::size_t k = 0; k < fields.size(); ++k) {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(fields[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[k].size()) {
        throw UserError(path + ":" + std::to_string(line_no) + ": column '" +
                        spec.inputs[static_cast<std::size_t>(table.columns[k])] + "': '" + fields[k] +
                        "' is not a number");
      }
      row[table.columns[k]] = value;
    }
    ++table.rows;
  }
  return table;
}

void add_eval(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("eval", "Evaluate a policy on each row of a CSV of states");
  auto file = std::make_shared<std::string>();
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto average = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  auto member = std::make_shared<int>(-1);
  cmd->add_option("file", *file, "Policy file (JSON), or an FGPRL front file with --member")->required();
  add_member_option(cmd, *member);
  cmd->add_option("--input", *input, "CSV with a header of plant input names, one state per row")->required();
  cmd->add_option("--out", *out, "Output CSV (default: stdout)");
  cmd->add_flag("--weighted-average", *average, "Print the weighted averages before tanh (what fuzzylite computes)");
  cmd->add_flag("--json", *json, "Print one JSON object {columns, rows}");
  cmd->callback([file, input, out, average, json, member] {
    const Policy policy = load(*file, *member);
    const PlantSpec& spec = spec_of(policy);
    const CompiledPolicy compiled = CompiledPolicy::compile(policy, spec);
    const StateTable table = read_states(*input, spec, compiled);
    std::vector<double> results(table.rows * compiled.action_count());
    if (*average) {
      for (std::size_t i = 0; i < table.rows; ++i) {
        compiled.weighted_average(std::span<const double>(table.states.data() + i * spec.inputs.size(), spec.inputs.size()),
                                  std::span<double>(results.data() + i * compiled.action_count(), compiled.action_count()));
      }
    } else {
      compiled.evaluate_batch(table.states.data(), table.rows, spec.inputs.size(), results.data());
    }
    std::vector<std::string> names;
    for (const ActionSpec& action : spec.actions) names.push_back(*average ? action.name + "_average" : action.name);
    std::string text;
    if (*json) {
      nlohmann::json rows = nlohmann::json::array();
      for (std::size_t i = 0; i < table.rows; ++i) {
        rows.push_back(std::vector<double>(results.begin() + static_cast<long>(i * names.size()),
                                           results.begin() + static_cast<long>((i + 1) * names.size())));
      }
      text = nlohmann::json{{"columns", names}, {"rows", rows}}.dump() + "\n";
    } else {
      for (std::size_t a = 0; a < names.size(); ++a) text += (a ? "," : "") + names[a];
      text += "\n";
      char number[40];
      for (std::size_t i = 0; i < table.rows; ++i) {
        for (std::size_t a = 0; a < names.size(); ++a) {
          std::snprintf(number, sizeof number, "%s%.17g", a ? "," : "", results[i * names.size() + a]);
          text += number;
        }
        text += "\n";
      }
    }
    emit(text, *out);
  });
}

void add_random(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("random", "Write a seeded random policy (for tests and demos)");
  auto plant = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto options = std::make_shared<RandomPolicyOptions>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--plant", *plant, "cartpole, ib or mountaincar")->required();
  cmd->add_option("--seed", *seed, "Random seed (default 1)");
  cmd->add_option("--rules", options->rules_per_base, "Rules per rule base (default 2)");
  cmd->add_option("--inputs-per-rule", options->inputs_per_rule, "Inputs per rule, 0 = all candidates (default 4)");
  cmd->add_option("--inputs", options->inputs, "Candidate input names (default: every plant input)")->delimiter(',');
  cmd->add_option("--out", *out, "Output file (default: stdout)");
  cmd->callback([plant, seed, options, out] {
    const PlantSpec* spec = find_plant_spec(*plant);
    if (spec == nullptr) throw UserError("--plant: unknown plant '" + *plant + "' (known: cartpole, ib)");
    Policy policy;
    try {
      policy = random_policy(*spec, *seed, *options);
    } catch (const std::invalid_argument& e) {
      throw UserError(e.what());
    }
    emit(to_json(policy), *out);
  });
}

const Registrar kRegistrar{"policy", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("policy", "Fuzzy policy files: show, validate, export (FLL/FCL), eval, random, publish");
  cmd->require_subcommand(1);
  add_show(*cmd);
  add_validate(*cmd);
  add_export(*cmd);
  add_eval(*cmd);
  add_random(*cmd);
  add_policy_publish(*cmd);
}};

}  // namespace
}  // namespace fuzzyrl::cli
