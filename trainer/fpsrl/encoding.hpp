#pragma once
// FPSRL's flat parameter vector (paper section 2.3, equation of x) <-> policy::Policy.
//
// A layout fixes the structure the swarm tunes: per action dimension, the inputs
// every rule reads (FPSRL rules use all selected inputs) and the number of rules C.
// For one rule base over D inputs the vector is, as in the paper,
//   (c_1^(1) .. c_D^(1), sigma_1^(1) .. sigma_D^(1), o^(1),  ...,
//    c_1^(C) .. c_D^(C), sigma_1^(C) .. sigma_D^(C), o^(C),  alpha)
// of size (2D + 1) C + 1; with several action dimensions one such block per rule
// base, in the order of the layout's bases (= the plant's actions), concatenated.
//
// Bounds (the PSO box) come from the data: for an input whose observed range is
// [lo, hi] (IB lagged inputs v@k share the range of the v column),
//   centre in [lo, hi],
//   sigma  in [sigma_min_fraction * (hi - lo), sigma_max_fraction * (hi - lo)]
//          (defaults 0.02 and 1.0: from a narrow bump to one spanning the range),
//   output in [-1, 1] (before tanh and action scaling),
//   alpha  in [0.1, 10] (alpha < 0 only mirrors the outputs, so it adds nothing;
//          10 is steep enough for bang-bang control: tanh(10 * 0.3) = 0.995).
// A constant input (hi == lo) is widened to lo - 0.5 .. hi + 0.5 so the box is
// never empty.
//
// Thread contract: a FlatEncoding is immutable after construction; decode() and
// encode() may be called from any number of threads at once. They allocate (they
// build Policy objects), so they are not real-time safe.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rt_controller/policy/policy.hpp"
#include "trainer/pso/pso.hpp"

namespace fuzzyrl::trainer {

// One rule base: which action, which inputs each of its rules reads, how many rules.
struct RuleBaseLayout {
  std::string action;
  std::vector<std::string> inputs;
  std::size_t rules = 2;
  // Mirrored pairs (an option beyond the paper, for plants with odd symmetry
  // f(-s) = -f(s) such as the cart-pole): the vector holds rules / 2 free rules, and
  // rule k + rules / 2 is rule k with every centre and the output negated (same
  // widths). The policy is an ordinary policy with `rules` rules and the paper's
  // complexity; the swarm searches half the parameters, and every policy it can
  // reach answers a mirrored state with the mirrored force.
  bool mirrored = false;
};

struct PolicyLayout {
  std::string plant;
  std::vector<RuleBaseLayout> bases;  // one per plant action, in the plant's order
};

// One rule base per action of `spec` over all its inputs, `rules` rules each.
PolicyLayout full_layout(const policy::PlantSpec& spec, std::size_t rules, bool mirrored = false);
// Cart-pole: one rule base (force) over theta, theta_dot, rho, rho_dot with `rules`
// rules; complexity 31 * rules + 1 (63, 125, 187, 249 for 2, 4, 6, 8 rules).
PolicyLayout cartpole_layout(std::size_t rules, bool mirrored = false);

// IB: for each action (delta_v, delta_g, delta_h) the first `top_k` names of its
// ordered feature list, `rules` rules each; two rules and top_k = 1..4 give the
// paper's complexities 99, 129, 159, 189. Throws std::invalid_argument if there are
// not three lists or a list is shorter than top_k.
PolicyLayout ib_layout(const std::vector<std::vector<std::string>>& features_per_action, std::size_t top_k,
                       std::size_t rules = 2);

// Complexity of the policies a layout produces (paper Table 1, policy::complexity()).
int layout_complexity(const PolicyLayout& layout);

// The observation an input name reads: "v@7" -> "v", "theta" -> "theta", "p" -> "p".
std::string observation_of_input(const std::string& input);

struct ValueRange {
  double low = 0.0;
  double high = 0.0;
};

struct EncodingOptions {
  double sigma_min_fraction = 0.02;
  double sigma_max_fraction = 1.0;
  double output_low = -1.0;
  double output_high = 1.0;
  double alpha_low = 0.1;
  double alpha_high = 10.0;
};

class FlatEncoding {
 public:
  // `input_ranges[i]` is the observed range of spec.inputs[i]. Throws
  // std::invalid_argument naming the field if the layout does not fit the spec
  // (unknown plant, action or input, wrong order, no rules, repeated input) or a
  // range or option is not finite / not ordered.
  FlatEncoding(const policy::PlantSpec& spec, PolicyLayout layout, const std::vector<ValueRange>& input_ranges,
               const EncodingOptions& options = {});

  std::size_t dimension() const { return bounds_.dimension(); }
  const PsoBounds& bounds() const { return bounds_; }
  const PolicyLayout& layout() const { return layout_; }
  int complexity() const { return layout_complexity(layout_); }
  // Human name of entry k, e.g. "force.rule[1].sigma(theta_dot)" or "delta_v.alpha".
  std::string parameter_name(std::size_t k) const;

  // x -> Policy (plant and structure from the layout, version 1). Throws
  // std::invalid_argument if x has the wrong size.
  policy::Policy decode(std::span<const double> x) const;
  // Policy -> x; the policy must have exactly the layout's structure (same actions,
  // rule counts, and every rule reading the layout's inputs in order). Throws
  // std::invalid_argument naming the first mismatch. decode(encode(p)) == p.
  std::vector<double> encode(const policy::Policy& policy) const;

 private:
  PolicyLayout layout_;
  PsoBounds bounds_;
  std::vector<std::string> names_;
};

}  // namespace fuzzyrl::trainer
