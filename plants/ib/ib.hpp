#pragma once
// The Industrial Benchmark dynamics (Siemens industrialbenchmark, Python
// implementation 2.0; see ../shared/reference/ib/IB_SPEC.md), ported to C++.
//
// Credit: the Industrial Benchmark is Copyright 2016-2017 Siemens AG (Python code
// under the MIT licence, repository under Apache-2.0). This port is written from
// the specification, not copied.
//
// Shape: IbModel is the immutable model (constants, mode, the 13 goldstone penalty
// functions precomputed); IbState is the mutable state; randomness comes from an
// injected IbRandom (plants/ib/ib_random.hpp).
//
// Thread contract: IbModel is immutable after construction and may be shared by any
// number of threads. An IbState and its IbRandom belong to one thread at a time.
// reset() and step() never allocate and are real-time safe (unless the random
// source throws, which only the replay source does).
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "plants/ib/ib_random.hpp"
#include "plants/ib/ib_steering.hpp"

namespace fuzzyrl::plants {

// Every variable of the IB (IB_SPEC.md §3). Values after the last step.
struct IbState {
  double p = 0.0;   // setpoint
  double v = 50.0;  // velocity steering
  double g = 50.0;  // gain steering
  double h = 50.0;  // shift steering
  double he = 0.0;  // effective shift
  double ve = 0.0;  // effective velocity
  double ge = 0.0;  // effective gain
  double hv = 0.0;  // fatigue latent (velocity)
  double hg = 0.0;  // fatigue latent (gain)
  double fb = 0.0;  // basic fatigue
  double f = 0.0;   // fatigue
  double coc = 0.0;                 // current operational cost
  std::array<double, 10> o{};       // operational-cost history, o[0] oldest
  double oc = 0.0;                  // convolved operational cost
  int gs_domain = 1;                // mis-calibration domain, +-1
  int gs_sys_response = 1;          // mis-calibration response, +-1
  int gs_phi_idx = 0;               // mis-calibration angle index in [-6, 6]
  double mc = 0.0;                  // mis-calibration value (column "MC")
  double c = 0.0;                   // consumption
  double cost = 0.0;                // 3f + c
  double reward = 0.0;              // -cost
  double sp_rate = 0.0;             // setpoint generator: change per step
  int sp_step = 0;                  // steps done in the current sequence
  int sp_len = 0;                   // length of the current sequence
  bool init = true;                 // history not yet filled
};

// Names of the full-state vector, in the golden files' column order ("p" ... "sp_len")
// followed by "init". ib_state_to_vector()/ib_state_from_vector() use this order.
inline constexpr std::size_t kIbStateSize = 34;
const std::array<const char*, kIbStateSize>& ib_state_names();
// Writes the state as kIbStateSize doubles (integers and the flag as exact values).
void ib_state_to_vector(const IbState& state, std::span<double> out);
// Reads a vector written by ib_state_to_vector(). Throws std::invalid_argument
// naming the entry when a value is not finite, out of its range, or not an integer
// where one is required.
IbState ib_state_from_vector(std::span<const double> in);

class IbModel {
 public:
  // stationary = false: the reference's drifting setpoint (IB_SPEC.md §6.1).
  explicit IbModel(bool stationary = true);

  bool stationary() const { return stationary_; }

  // The reference constructor for setpoint p0 (IB_SPEC.md §5): initial values,
  // the three setpoint-sequence draws (in both modes), one step with action 0.
  // The caller seeds `rng` beforehand. Throws std::invalid_argument if p0 is not
  // in [0, 100] (configuration time).
  void reset(IbState& state, double p0, IbRandom& rng) const;

  // One step (IB_SPEC.md §6) with the action as given; it is clipped to [-1, 1]
  // here. The caller must not pass NaN/inf (IbPlant refuses them).
  void step(IbState& state, double delta_v, double delta_g, double delta_h, IbRandom& rng) const;

  // The goldstone penalty P_j(x) with j = phi_idx + 6 (IB_SPEC.md §7).
  double penalty(int phi_idx, double x) const;

  // The shape behind penalty(phi_idx, x), for vectorised copies of it (the IB world
  // model's features): with t = x am / ao for |x| <= ao, else sign(x) (am + sc
  // (|x| - ao)^ex), P = -an t^2 + bn t^4 + kn sn t.
  struct PenaltyShape {
    double sn;       // sin(psi)
    double rho_opt;  // desired optimum radius
    double ao;       // |rho_opt|
    double am;       // |rho_min|
    double ex;       // exponent of the outer radius transformation
    double sc;       // scale of the outer radius transformation
  };
  const PenaltyShape& penalty_shape(int phi_idx) const;
  static double penalty_an();
  static double penalty_bn();
  static double penalty_kn();

  // Exposed for tests: radius of the NLGP minimum computed from the formula with
  // std::cbrt (the model itself uses the reference's tabulated values).
  static double computed_rho_min(int phi_idx);

 private:
  void update_setpoint(IbState& s, IbRandom& rng) const;
  static void new_setpoint_sequence(IbState& s, IbRandom& rng);
  static void apply_action(IbState& s, double delta_v, double delta_g, double delta_h);
  static void update_fatigue(IbState& s, IbRandom& rng);
  static void update_operational_cost(IbState& s);
  void update_mis_calibration(IbState& s) const;
  static void update_consumption(IbState& s, IbRandom& rng);

  bool stationary_;
  std::array<PenaltyShape, 13> shapes_{};
};

}  // namespace fuzzyrl::plants
