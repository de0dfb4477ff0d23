// JSON policy files: strict reading (types, unknown fields, sizes), exact round trip.
#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/bounded_json.hpp"
#include "rt_controller/policy/input_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fuzzyrl::policy {
namespace {

using nlohmann::json;

std::string type_name(const json& j) { return j.type_name(); }

// Field names a JSON object may hold; anything else is a typo worth reporting.
void reject_unknown_fields(const json& object, const std::string& path, std::initializer_list<const char*> known) {
  for (const auto& item : object.items()) {
    bool ok = false;
    for (const char* name : known) ok = ok || item.key() == name;
    if (!ok) throw ValidationError(path.empty() ? item.key() : path + "." + item.key(), "unknown field");
  }
}

const json& member(const json& object, const std::string& path, const char* name) {
  const auto it = object.find(name);
  const std::string field = path.empty() ? std::string(name) : path + "." + name;
  if (it == object.end()) throw ValidationError(field, "missing");
  return *it;
}

std::string field_path(const std::string& path, const char* name) {
  return path.empty() ? std::string(name) : path + "." + name;
}

const json& object_at(const json& j, const std::string& path) {
  if (!j.is_object()) throw ValidationError(path, "expected an object, got " + type_name(j));
  return j;
}

// A number that is finite as a double: JSON has no NaN, but "nan" strings and
// out-of-range literals such as 1e999 (parsed as inf) must not pass.
double number_at(const json& object, const std::string& path, const char* name) {
  const json& j = member(object, path, name);
  if (!j.is_number()) throw ValidationError(field_path(path, name), "expected a number, got " + type_name(j));
  const double value = j.get<double>();
  if (!std::isfinite(value)) {
    throw ValidationError(field_path(path, name), "must be a finite number, got " + format_number(value));
  }
  return value;
}

std::string string_at(const json& object, const std::string& path, const char* name) {
  const json& j = member(object, path, name);
  if (!j.is_string()) throw ValidationError(field_path(path, name), "expected a string, got " + type_name(j));
  return j.get<std::string>();
}

const json& array_at(const json& object, const std::string& path, const char* name, std::size_t limit) {
  const json& j = member(object, path, name);
  if (!j.is_array()) throw ValidationError(field_path(path, name), "expected an array, got " + type_name(j));
  if (j.size() > limit) {
    throw ValidationError(field_path(path, name),
                          std::to_string(j.size()) + " entries exceed the limit of " + std::to_string(limit));
  }
  return j;
}

Membership parse_membership(const json& j, const std::string& path) {
  object_at(j, path);
  reject_unknown_fields(j, path, {"input", "center", "sigma"});
  Membership m;
  m.input = string_at(j, path, "input");
  m.center = number_at(j, path, "center");
  m.sigma = number_at(j, path, "sigma");
  return m;
}

Rule parse_rule(const json& j, std::size_t b, std::size_t r, const Limits& limits) {
  const std::string path = rule_path(b, r);
  object_at(j, path);
  reject_unknown_fields(j, path, {"output", "dims"});
  Rule rule;
  rule.output = number_at(j, path, "output");
  const json& dims = array_at(j, path, "dims", limits.max_dims_per_rule);
  rule.dims.reserve(dims.size());
  for (std::size_t d = 0; d < dims.size(); ++d) rule.dims.push_back(parse_membership(dims[d], dim_path(b, r, d)));
  return rule;
}

RuleBase parse_rule_base(const json& j, std::size_t b, const Limits& limits) {
  const std::string path = base_path(b);
  object_at(j, path);
  reject_unknown_fields(j, path, {"action", "alpha", "rules"});
  RuleBase base;
  base.action = string_at(j, path, "action");
  base.alpha = number_at(j, path, "alpha");
  const json& rules = array_at(j, path, "rules", limits.max_rules_per_base);
  base.rules.reserve(rules.size());
  for (std::size_t r = 0; r < rules.size(); ++r) base.rules.push_back(parse_rule(rules[r], b, r, limits));
  return base;
}

void check_format(const json& doc) {
  const std::string format = string_at(doc, "", "format");
  if (format != kPolicyFormat) {
    throw ValidationError("format", "expected '" + std::string(kPolicyFormat) + "', got '" + format + "'");
  }
  const json& version = member(doc, "", "format_version");
  if (!version.is_number_integer() || version.get<long long>() != kPolicyFormatVersion) {
    throw ValidationError("format_version", "expected " + std::to_string(kPolicyFormatVersion) + ", got " +
                                                version.dump());
  }
}

std::uint64_t policy_version(const json& doc) {
  const json& j = member(doc, "", "version");
  if (!j.is_number_unsigned()) {
    throw ValidationError("version", "expected a non-negative integer, got " + j.dump());
  }
  return j.get<std::uint64_t>();
}

}  // namespace

Policy parse_policy(std::string_view text, const Limits& limits) {
  if (text.size() > limits.max_file_bytes) {
    throw ValidationError("", "document of " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                                  std::to_string(limits.max_file_bytes));
  }
  json doc;
  try {
    doc = parse_bounded_json(text);
  } catch (const JsonTooDeep& e) {
    throw ValidationError("", e.what());
  } catch (const json::exception& e) {
    // parse_error (syntax, with line and column) or out_of_range (a number such as
    // 1e999 that overflows a double).
    throw ValidationError("", std::string("malformed JSON: ") + e.what());
  }
  object_at(doc, "(document)");
  reject_unknown_fields(doc, "",
                        {"format", "format_version", "plant", "version", "kind", "random_seed", "rule_bases", "provenance"});
  check_format(doc);

  Policy policy;
  policy.plant = string_at(doc, "", "plant");
  const PlantSpec* spec = find_plant_spec(policy.plant);
  if (spec == nullptr) throw ValidationError("plant", "unknown plant '" + policy.plant + "' (known: cartpole, ib)");
  policy.version = policy_version(doc);
  // "kind" is optional (files before it are fuzzy policies); a uniform_random policy
  // needs its "random_seed" and may leave out the (empty) "rule_bases".
  if (doc.contains("kind")) {
    const std::string kind = string_at(doc, "", "kind");
    if (!parse_kind(kind, policy.kind)) {
      throw ValidationError("kind", "unknown kind '" + kind + "' (known: fuzzy, uniform_random)");
    }
  }
  if (policy.kind == PolicyKind::kUniformRandom) {
    const json& seed = member(doc, "", "random_seed");
    if (!seed.is_number_unsigned()) {
      throw ValidationError("random_seed", "expected a non-negative integer, got " + seed.dump());
    }
    policy.random_seed = seed.get<std::uint64_t>();
  } else if (doc.contains("random_seed")) {
    throw ValidationError("random_seed", "only a uniform_random policy has a random_seed");
  }
  if (policy.kind == PolicyKind::kFuzzy || doc.contains("rule_bases")) {
    const json& bases = array_at(doc, "", "rule_bases", limits.max_rule_bases);
    policy.rule_bases.reserve(bases.size());
    for (std::size_t b = 0; b < bases.size(); ++b) policy.rule_bases.push_back(parse_rule_base(bases[b], b, limits));
  }
  if (doc.contains("provenance")) {
    const json& provenance = doc["provenance"];
    if (!provenance.is_object()) throw ValidationError("provenance", "expected an object, got " + type_name(provenance));
    policy.provenance_json = provenance.dump();
  }
  validate(policy, *spec, limits);
  return policy;
}

Policy read_policy_file(const std::string& path, const Limits& limits) {
  std::ifstream in;
  try {
    in = open_input_file(path, std::ios::binary);
  } catch (const std::runtime_error& e) {
    throw ValidationError("", e.what());
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw ValidationError("", path + ": cannot read: " + ec.message());
  if (size > limits.max_file_bytes) {
    throw ValidationError("", path + ": file of " + std::to_string(size) + " bytes exceeds the limit of " +
                                  std::to_string(limits.max_file_bytes));
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_policy(text.str(), limits);
  } catch (const ValidationError& e) {
    throw ValidationError(e.path().empty() ? path : path + ": " + e.path(), e.reason());
  }
}

std::string to_json(const Policy& policy) {
  // ordered_json keeps the fields in reading order (plant first, rules last but one).
  using ojson = nlohmann::ordered_json;
  ojson bases = ojson::array();
  for (const RuleBase& base : policy.rule_bases) {
    ojson rules = ojson::array();
    for (const Rule& rule : base.rules) {
      ojson dims = ojson::array();
      for (const Membership& m : rule.dims) {
        dims.push_back(ojson{{"input", m.input}, {"center", m.center}, {"sigma", m.sigma}});
      }
      rules.push_back(ojson{{"output", rule.output}, {"dims", std::move(dims)}});
    }
    bases.push_back(ojson{{"action", base.action}, {"alpha", base.alpha}, {"rules", std::move(rules)}});
  }
  ojson doc;
  doc["format"] = kPolicyFormat;
  doc["format_version"] = kPolicyFormatVersion;
  doc["plant"] = policy.plant;
  doc["version"] = policy.version;
  // Fuzzy policy files stay exactly as before the kind field existed.
  if (policy.kind == PolicyKind::kUniformRandom) {
    doc["kind"] = kind_name(policy.kind);
    doc["random_seed"] = policy.random_seed;
  }
  doc["rule_bases"] = std::move(bases);
  doc["provenance"] = policy.provenance_json.empty() ? ojson::object() : parse_bounded_json<ojson>(policy.provenance_json);
  return doc.dump(2) + "\n";
}

void write_policy_file(const Policy& policy, const std::string& path) {
  const std::string text = to_json(policy);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace fuzzyrl::policy
