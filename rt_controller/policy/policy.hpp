#pragma once
// The fuzzy policy: the one object every part of fuzzyrl passes around.
//
// Paper (Hein et al., GECCO'18) section 2.2, generalised as FGPRL needs it: one
// rule base per action dimension; rule i has a subset of named inputs, each with a
// Gaussian membership exp(-(c - s)^2 / (2 sigma^2)), and an output constant o_i;
// its activation m_i is the product over its dimensions (1 with no dimensions).
// Rule base output = tanh(alpha * sum m_i o_i / sum m_i), scaled to the action range.
//
// Policy is the editable, serialisable description (names, vectors). Before anything
// runs it, it is validated against its plant's PlantSpec and compiled into a
// CompiledPolicy: flat arrays with input names resolved to indices, immutable,
// evaluated without allocation.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fuzzyrl::policy {

// ---------------------------------------------------------------------------
// Plants as the policy runtime sees them: named inputs and ranged actions.
// ---------------------------------------------------------------------------
struct ActionSpec {
  std::string name;
  double low = -1.0;
  double high = 1.0;
  std::string unit;  // "N" for the cart-pole's force; "" for the IB's dimensionless deltas
};

struct PlantSpec {
  std::string name;                  // "cartpole", "ib", "mountaincar"
  std::vector<std::string> inputs;   // every input name a policy may read, by index
  std::vector<ActionSpec> actions;   // one rule base per action, in this order
  int history = 1;                   // observation steps the inputs span (IB: 30)
  // The physical range of each observation value (inputs.size() / history of them,
  // the plant's observation_ranges(); a test checks they agree), and its unit ("" for
  // the IB's dimensionless values), for exports and rule text an engineer reads.
  struct ValueRange {
    double low = 0.0, high = 0.0;
    std::string unit;
  };
  std::vector<ValueRange> value_ranges;
  // Index of `input` in `inputs`, or -1. IB also accepts "p" for "p@0".
  int input_index(const std::string& input) const;
  // The range of input `index` (any lag of the same observation value shares it).
  const ValueRange& input_range(int index) const { return value_ranges[static_cast<std::size_t>(index) % value_ranges.size()]; }
};

// Cart-pole: inputs theta, theta_dot, rho, rho_dot; action force in [-30, 30] N.
const PlantSpec& cartpole_spec();
// IB: inputs v@k, g@k, h@k, p@k, c@k, f@k for k = 0..29 (index 6k + j, j in v,g,h,p,c,f);
// actions delta_v, delta_g, delta_h in [-1, 1].
const PlantSpec& ib_spec();
// Mountain car: inputs position, velocity; action force in [-1, 1].
const PlantSpec& mountaincar_spec();
// The spec of a plant by name, or nullptr.
const PlantSpec* find_plant_spec(const std::string& name);

// ---------------------------------------------------------------------------
// The description.
// ---------------------------------------------------------------------------
struct Membership {
  std::string input;   // a name of PlantSpec::inputs
  double center = 0.0;
  double sigma = 1.0;
};

struct Rule {
  std::vector<Membership> dims;  // may be empty: activation 1
  double output = 0.0;           // in [-1, 1] by convention, before tanh
};

struct RuleBase {
  std::string action;   // a name of PlantSpec::actions
  double alpha = 1.0;
  std::vector<Rule> rules;
};

// What a policy computes. Every learned policy is kFuzzy. kUniformRandom is the
// exploration policy of the paper's data sets: uniformly random actions, no rules
// (rule_bases empty). It stays a pure function of the observation so that it runs
// where a fuzzy policy runs (RT thread, batched fitness) without state of its own:
// each action is a 64-bit hash of random_seed, the action index and the bit patterns
// of the newest observation step's inputs, mapped to [low, high) of the action.
// Along a trajectory the state never repeats, so successive actions are independent
// uniform draws; the same state and seed give the same action (reproducible).
enum class PolicyKind { kFuzzy, kUniformRandom };

// "fuzzy" / "uniform_random" (the policy file's "kind" field); parse returns false
// for any other text.
const char* kind_name(PolicyKind kind);
bool parse_kind(const std::string& text, PolicyKind& kind);

struct Policy {
  std::string plant;            // PlantSpec::name
  std::uint64_t version = 1;    // must increase for a hot swap to be accepted
  std::vector<RuleBase> rule_bases;
  std::string provenance_json = "{}";  // free JSON object: data, model, method, seed, ...
  PolicyKind kind = PolicyKind::kFuzzy;
  std::uint64_t random_seed = 0;  // kUniformRandom only
};

// A kUniformRandom policy for `plant` (no rule bases).
Policy uniform_random_policy(const std::string& plant, std::uint64_t seed, std::uint64_t version);

// Complexity by the paper's Table 1: each rule 10, each dimension in a rule
// 2 + 1 + 1 + 1 (node, variable, c, sigma), each rule output 1, each alpha 1.
// So a rule over k inputs costs 11 + 5k; two 4-input rules plus alpha cost 63.
// A kUniformRandom policy has no rules: complexity 0.
int complexity(const Policy& policy);

}  // namespace fuzzyrl::policy
