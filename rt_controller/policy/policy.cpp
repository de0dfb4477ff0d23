// Plant specs as the policy runtime sees them, and the paper's complexity measure.
#include "rt_controller/policy/policy.hpp"

#include <array>
#include <numbers>

namespace fuzzyrl::policy {
namespace {

PlantSpec make_cartpole_spec() {
  PlantSpec spec;
  spec.name = "cartpole";
  spec.inputs = {"theta", "theta_dot", "rho", "rho_dot"};
  spec.actions = {ActionSpec{"force", -30.0, 30.0, "N"}};
  spec.history = 1;
  spec.value_ranges = {{-std::numbers::pi, std::numbers::pi, "rad"}, {-20.0, 20.0, "rad/s"}, {-15.0, 15.0, "m"},
                       {-12.0, 12.0, "m/s"}};
  return spec;
}

// The IB window: index 6k + j for lag k and observation j (v, g, h, p, c, f).
PlantSpec make_ib_spec() {
  constexpr int kHistory = 30;
  constexpr std::array<const char*, 6> kObservations{"v", "g", "h", "p", "c", "f"};
  PlantSpec spec;
  spec.name = "ib";
  spec.history = kHistory;
  spec.inputs.reserve(kHistory * kObservations.size());
  for (int k = 0; k < kHistory; ++k) {
    for (const char* obs : kObservations) spec.inputs.push_back(std::string(obs) + "@" + std::to_string(k));
  }
  spec.actions = {ActionSpec{"delta_v", -1.0, 1.0, ""}, ActionSpec{"delta_g", -1.0, 1.0, ""},
                  ActionSpec{"delta_h", -1.0, 1.0, ""}};
  // The benchmark's values are dimensionless: v, g, h, p in [0, 100], consumption and fatigue >= 0.
  spec.value_ranges = {{0, 100, ""}, {0, 100, ""}, {0, 100, ""}, {0, 100, ""}, {0, 5000, ""}, {0, 300, ""}};
  return spec;
}

// The mountain car: position in [-1.2, 0.6], velocity in [-0.07, 0.07] (units of the
// benchmark: one step is the time unit), force in [-1, 1].
PlantSpec make_mountaincar_spec() {
  PlantSpec spec;
  spec.name = "mountaincar";
  spec.inputs = {"position", "velocity"};
  spec.actions = {ActionSpec{"force", -1.0, 1.0, ""}};
  spec.history = 1;
  spec.value_ranges = {{-1.2, 0.6, ""}, {-0.07, 0.07, ""}};
  return spec;
}

}  // namespace

int PlantSpec::input_index(const std::string& input) const {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i] == input) return static_cast<int>(i);
  }
  // The paper writes the IB's setpoint without a lag: "p" is the current p@0.
  if (name == "ib" && input == "p") return input_index("p@0");
  return -1;
}

const PlantSpec& cartpole_spec() {
  static const PlantSpec spec = make_cartpole_spec();
  return spec;
}

const PlantSpec& ib_spec() {
  static const PlantSpec spec = make_ib_spec();
  return spec;
}

const PlantSpec& mountaincar_spec() {
  static const PlantSpec spec = make_mountaincar_spec();
  return spec;
}

const PlantSpec* find_plant_spec(const std::string& name) {
  if (name == cartpole_spec().name) return &cartpole_spec();
  if (name == ib_spec().name) return &ib_spec();
  if (name == mountaincar_spec().name) return &mountaincar_spec();
  return nullptr;
}

int complexity(const Policy& policy) {
  constexpr int kAlpha = 1;
  constexpr int kRule = 10;
  constexpr int kRuleOutput = 1;
  constexpr int kDimension = 2 + 1 + 1 + 1;  // node, variable, centre, sigma
  int total = 0;
  for (const RuleBase& base : policy.rule_bases) {
    total += kAlpha;
    for (const Rule& rule : base.rules) {
      total += kRule + kRuleOutput + kDimension * static_cast<int>(rule.dims.size());
    }
  }
  return total;
}

const char* kind_name(PolicyKind kind) {
  return kind == PolicyKind::kUniformRandom ? "uniform_random" : "fuzzy";
}

bool parse_kind(const std::string& text, PolicyKind& kind) {
  if (text == "fuzzy") {
    kind = PolicyKind::kFuzzy;
  } else if (text == "uniform_random") {
    kind = PolicyKind::kUniformRandom;
  } else {
    return false;
  }
  return true;
}

Policy uniform_random_policy(const std::string& plant, std::uint64_t seed, std::uint64_t version) {
  Policy p;
  p.plant = plant;
  p.version = version;
  p.kind = PolicyKind::kUniformRandom;
  p.random_seed = seed;
  p.provenance_json = R"({"method":"uniform_random","seed":)" + std::to_string(seed) + "}";
  return p;
}

}  // namespace fuzzyrl::policy
