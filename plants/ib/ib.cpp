// The IB dynamics, following IB_SPEC.md section by section. Every formula keeps the
// reference's bracketing (the spec's left-to-right rule), and this file is built
// with -ffp-contract=off, because the golden trajectories are reproduced to the
// last bit and an FMA would change roundings.
#include "plants/ib/ib.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fuzzyrl::plants {
namespace {

// ---- constants (IB_SPEC.md §2) ----
constexpr double kPi = 3.141592653589793;
constexpr double kSafeZone = 0.12940952255126037;  // z = sin(15 deg) / 2
constexpr double kShiftRequired = 0.25881904510252074;  // S_req = sin(15 deg)
constexpr int kStrongest = 6;  // k = N_gs / 4
constexpr double kAn = 0.5849066324029353;
constexpr double kBn = 0.29245331620146764;
constexpr double kKn = -0.636765687358596;
constexpr double kQhB = -0.19245008972987526;
constexpr std::array<double, 10> kConvolution = {0.11111, 0.22222, 0.33333, 0.22222, 0.11111, 0, 0, 0, 0, 0};

// rho_min per angle index -6..6 as the reference computes it (scipy's Cephes cbrt;
// glibc's cbrt is 1 ulp lower at i = 6), so the port agrees bit for bit.
constexpr std::array<double, 13> kRhoMin = {
    -1.204892996301348,  -1.1993318723919444, -1.1826274907236072, -1.1547005383792515, -1.1153550716504106,
    -1.064138980767423,  1.0,                 1.064138980767423,   1.1153550716504106,  1.1547005383792515,
    1.1826274907236072,  1.1993318723919442,  1.204892996301348};

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
int sign(int x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

// Floating modulo with a non-negative result (IB_SPEC.md §1).
double positive_mod(double a, double b) {
  double r = std::fmod(a, b);
  if (r != 0 && r < 0) r += b;
  return r;
}

// glibc's pow is not always correctly rounded, and the reference squares g with
// pow(g, 2.0); the volatile exponent keeps the compiler from rewriting it as g*g.
double pow_runtime(double x, double y) {
  volatile double exponent = y;
  return std::pow(x, exponent);
}

// psi = mod(phi_i, 2 pi) for angle index i; sin is taken of psi, not phi_i.
double angle_psi(int i) { return positive_mod(((2 * i) * kPi) / 24, 2.0 * kPi); }

}  // namespace

// ---- full-state vector ----

const std::array<const char*, kIbStateSize>& ib_state_names() {
  static const std::array<const char*, kIbStateSize> names = {
      "p",  "v",  "g",  "h",  "he", "ve", "ge", "hv", "hg", "fb", "f", "coc",
      "o0", "o1", "o2", "o3", "o4", "o5", "o6", "o7", "o8", "o9", "oc",
      "gs_domain", "gs_sys_response", "gs_phi_idx", "MC", "c", "cost", "reward",
      "sp_rate", "sp_step", "sp_len", "init"};
  return names;
}

void ib_state_to_vector(const IbState& s, std::span<double> out) {
  if (out.size() != kIbStateSize) {
    throw std::invalid_argument("IB state vector needs " + std::to_string(kIbStateSize) + " entries, got " +
                                std::to_string(out.size()));
  }
  const double head[] = {s.p, s.v, s.g, s.h, s.he, s.ve, s.ge, s.hv, s.hg, s.fb, s.f, s.coc};
  std::size_t k = 0;
  for (double x : head) out[k++] = x;
  for (double x : s.o) out[k++] = x;
  out[k++] = s.oc;
  out[k++] = s.gs_domain;
  out[k++] = s.gs_sys_response;
  out[k++] = s.gs_phi_idx;
  out[k++] = s.mc;
  out[k++] = s.c;
  out[k++] = s.cost;
  out[k++] = s.reward;
  out[k++] = s.sp_rate;
  out[k++] = s.sp_step;
  out[k++] = s.sp_len;
  out[k++] = s.init ? 1.0 : 0.0;
}

namespace {

// Reads entry k of a state vector, checking it is finite and in [lo, hi].
double checked(std::span<const double> in, std::size_t k, double lo, double hi) {
  const double x = in[k];
  if (!std::isfinite(x) || x < lo || x > hi) {
    throw std::invalid_argument("IB state entry '" + std::string(ib_state_names()[k]) + "' = " + std::to_string(x) +
                                " is not a finite value in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

int checked_int(std::span<const double> in, std::size_t k, double lo, double hi) {
  const double x = checked(in, k, lo, hi);
  if (x != std::floor(x)) {
    throw std::invalid_argument("IB state entry '" + std::string(ib_state_names()[k]) + "' = " + std::to_string(x) +
                                " is not an integer");
  }
  return static_cast<int>(x);
}

int checked_sign(std::span<const double> in, std::size_t k) {
  const int x = checked_int(in, k, -1, 1);
  if (x == 0) {
    throw std::invalid_argument("IB state entry '" + std::string(ib_state_names()[k]) + "' must be +1 or -1, got 0");
  }
  return x;
}

}  // namespace

IbState ib_state_from_vector(std::span<const double> in) {
  if (in.size() != kIbStateSize) {
    throw std::invalid_argument("IB state vector needs " + std::to_string(kIbStateSize) + " entries, got " +
                                std::to_string(in.size()));
  }
  constexpr double kBig = std::numeric_limits<double>::max();
  IbState s;
  s.p = checked(in, 0, 0, 100);
  s.v = checked(in, 1, 0, 100);
  s.g = checked(in, 2, 0, 100);
  s.h = checked(in, 3, 0, 100);
  s.he = checked(in, 4, -1.5, 1.5);
  s.ve = checked(in, 5, -kBig, kBig);
  s.ge = checked(in, 6, -kBig, kBig);
  s.hv = checked(in, 7, 0, 5);
  s.hg = checked(in, 8, 0, 5);
  s.fb = checked(in, 9, 0, kBig);
  s.f = checked(in, 10, 0, kBig);
  s.coc = checked(in, 11, 0, kBig);
  for (std::size_t i = 0; i < s.o.size(); ++i) s.o[i] = checked(in, 12 + i, 0, kBig);
  s.oc = checked(in, 22, 0, kBig);
  s.gs_domain = checked_sign(in, 23);
  s.gs_sys_response = checked_sign(in, 24);
  s.gs_phi_idx = checked_int(in, 25, -kStrongest, kStrongest);
  s.mc = checked(in, 26, -kBig, kBig);
  s.c = checked(in, 27, -kBig, kBig);
  s.cost = checked(in, 28, -kBig, kBig);
  s.reward = checked(in, 29, -kBig, kBig);
  s.sp_rate = checked(in, 30, -1, 1);
  s.sp_step = checked_int(in, 31, 0, 1e9);
  s.sp_len = checked_int(in, 32, 0, 1e9);
  s.init = checked_int(in, 33, 0, 1) == 1;
  return s;
}

// ---- model ----

IbModel::IbModel(bool stationary) : stationary_(stationary) {
  for (int i = -kStrongest; i <= kStrongest; ++i) {
    const double psi = angle_psi(i);
    PenaltyShape& shape = shapes_[static_cast<std::size_t>(i + kStrongest)];
    shape.sn = std::sin(psi);
    shape.rho_opt = std::max(std::abs(shape.sn), kShiftRequired);
    if (psi >= kPi) shape.rho_opt = -shape.rho_opt;
    shape.ao = std::abs(shape.rho_opt);
    shape.am = std::abs(kRhoMin[static_cast<std::size_t>(i + kStrongest)]);
    shape.ex = (2 - shape.ao) / (2 - shape.am);
    shape.sc = (2 - shape.am) / std::pow(2 - shape.ao, shape.ex);
  }
}

double IbModel::computed_rho_min(int phi_idx) {
  const double sn = std::sin(angle_psi(phi_idx));
  const double qh = (kKn * std::abs(sn)) / (8 * kBn);
  const double sg = sn == 0 ? 1.0 : sign(sn);
  if (qh <= kQhB) {
    // At i = +-3 qh equals qh_b to the last bit; the guard keeps sqrt off negatives.
    const double u = std::cbrt(((-sg) * qh) + std::sqrt(std::max(0.0, (qh * qh) - (1.0 / 27.0))));
    return u + (1 / (3 * u));
  }
  return (sg * std::sqrt(4.0 / 3.0)) * std::cos((1.0 / 3.0) * std::acos((-qh) * std::sqrt(27.0)));
}

const IbModel::PenaltyShape& IbModel::penalty_shape(int phi_idx) const {
  return shapes_[static_cast<std::size_t>(phi_idx + kStrongest)];
}
double IbModel::penalty_an() { return kAn; }
double IbModel::penalty_bn() { return kBn; }
double IbModel::penalty_kn() { return kKn; }

double IbModel::penalty(int phi_idx, double x) const {
  const PenaltyShape& s = shapes_[static_cast<std::size_t>(phi_idx + kStrongest)];
  // Radius transformation moving the NLGP minimum from rho_min to rho_opt.
  double t = 0.0;
  if (std::abs(x) <= s.ao) {
    t = (x * s.am) / s.ao;
  } else {
    t = sign(x) * (s.am + (s.sc * std::pow(std::abs(x) - s.ao, s.ex)));
  }
  const double r2 = t * t;
  return (((-kAn) * r2) + (kBn * (r2 * r2))) + ((kKn * s.sn) * t);
}

void IbModel::reset(IbState& state, double p0, IbRandom& rng) const {
  if (!(p0 >= 0.0 && p0 <= 100.0)) {
    throw std::invalid_argument("IB setpoint " + std::to_string(p0) + " is not in [0, 100]");
  }
  state = IbState{};
  state.p = p0;
  // The reference draws a setpoint sequence in both modes before its first step.
  new_setpoint_sequence(state, rng);
  step(state, 0.0, 0.0, 0.0, rng);
}

void IbModel::step(IbState& s, double delta_v, double delta_g, double delta_h, IbRandom& rng) const {
  update_setpoint(s, rng);
  apply_action(s, delta_v, delta_g, delta_h);
  update_fatigue(s, rng);
  update_operational_cost(s);
  update_mis_calibration(s);
  update_consumption(s, rng);
  s.cost = (3.0 * s.f) + (1.0 * s.c);
  s.reward = -s.cost;
}

// §5 step 3 / §6.1: RandInt(1,100), U(), U().
void IbModel::new_setpoint_sequence(IbState& s, IbRandom& rng) {
  s.sp_len = rng.rand_int(1, 100);
  s.sp_step = 0;
  s.sp_rate = (2 * rng.uniform()) - 1;
  if (rng.uniform() < 0.1) s.sp_rate = s.sp_rate * 0.0;
}

// §6.1: only the non-stationary mode moves p. A rate flip at a bound does not
// change this step's p, which is clipped instead.
void IbModel::update_setpoint(IbState& s, IbRandom& rng) const {
  if (stationary_) return;
  if (s.sp_step == s.sp_len) new_setpoint_sequence(s, rng);
  const double pn = s.p + s.sp_rate;
  if (pn > 100 || pn < 0) {
    if (rng.uniform() > 0.5) s.sp_rate = -s.sp_rate;
  }
  s.p = ib_clip(pn, 0, 100);
  s.sp_step = s.sp_step + 1;
}

// §6.2, shared with world models through ib_steering.hpp.
void IbModel::apply_action(IbState& s, double delta_v, double delta_g, double delta_h) {
  s.v = ib_next_velocity(s.v, delta_v);
  s.g = ib_next_gain(s.g, delta_g);
  s.h = ib_next_shift(s.h, delta_h);
  s.he = ib_effective_shift(s.h, s.p);
}

// §6.3: effective actions, six draws, latent update, fatigue.
void IbModel::update_fatigue(IbState& s, IbRandom& rng) {
  const double p = s.p;
  const auto a_of = [p](double x) { return (x + 101) - p; };
  const auto b_of = [p](double y) { return (y + 1) + p; };
  const auto alpha_u = [&](double x, double y) { return (b_of(y) + 1) / a_of(x); };
  s.ve = (alpha_u(s.v, s.g) - alpha_u(100, 0)) / (alpha_u(0, 100) - alpha_u(100, 0));
  s.ge = ((1 / b_of(s.g)) - (1 / b_of(100))) / ((1 / b_of(0)) - (1 / b_of(100)));

  const double eg = rng.exponential(0.1);
  const double ev = rng.exponential(0.1);
  const double ug = rng.uniform();
  const double uv = rng.uniform();
  const double bg = rng.bernoulli(ib_clip(s.ge, 0.001, 0.999));
  const double bv = rng.bernoulli(ib_clip(s.ve, 0.001, 0.999));

  double ng = 2.0 * ((1.0 / (1.0 + std::exp(-eg))) - 0.5);
  double nv = 2.0 * ((1.0 / (1.0 + std::exp(-ev))) - 0.5);
  // The spike is scaled by the unclipped effective action.
  ng = ng + ((((1 - ng) * ug) * bg) * s.ge);
  nv = nv + ((((1 - nv) * uv) * bv) * s.ve);

  // Each latent is tested against its own effective action and previous value.
  if (s.ge <= 0.05) {
    s.hg = s.ge;
  } else if (s.hg >= 1.2) {
    s.hg = std::min(5.0, 1.1 * s.hg);
  } else {
    s.hg = (0.9 * s.hg) + (ng / 3.0);
  }
  if (s.ve <= 0.05) {
    s.hv = s.ve;
  } else if (s.hv >= 1.2) {
    s.hv = std::min(5.0, 1.1 * s.hv);
  } else {
    s.hv = (0.9 * s.hv) + (nv / 3.0);
  }

  // The cap returns 5.0 exactly, so the equality test is the reference's.
  double m = 0.0;
  if (std::max(s.hv, s.hg) == 5.0) {
    m = 1.0 / (1.0 + std::exp(-rng.normal(2.4, 0.4)));
  } else {
    m = std::max(nv, ng);
  }
  s.fb = std::max(0.0, (30000.0 / ((5.0 * s.v) + 100.0)) - (0.01 * pow_runtime(s.g, 2.0)));
  s.f = (s.fb * (1.0 + (2.0 * m))) / 3.0;
}

// §6.4 and §6.5: current cost into the history, delayed cost as a left-to-right dot.
void IbModel::update_operational_cost(IbState& s) {
  s.coc = std::exp((((2.0 * s.p) + (2.5 * s.g)) + (4.0 * s.v)) / 100.0);
  if (s.init) {
    for (double& x : s.o) x = x + s.coc;
    s.init = false;
  } else {
    for (std::size_t i = 0; i + 1 < s.o.size(); ++i) s.o[i] = s.o[i + 1];
    s.o.back() = s.coc;
  }
  double oc = 0.0;
  for (std::size_t i = 0; i < s.o.size(); ++i) oc = oc + (s.o[i] * kConvolution[i]);
  s.oc = oc;
}

// §6.6: goldstone dynamics on the effective shift, then MC = -P_j(he).
void IbModel::update_mis_calibration(IbState& s) const {
  const double x = s.he;
  const bool in_safe_zone = std::abs(x) <= kSafeZone;
  int d = s.gs_domain;
  int r = s.gs_sys_response;
  int phi = s.gs_phi_idx;

  const int d_old = d;
  if (!in_safe_zone) d = static_cast<int>(sign(x));
  if (d != d_old) r = 1;

  // The "no turn" test uses the new domain.
  int angular_step = 0;
  if (in_safe_zone) {
    angular_step = -sign(phi);
  } else if (phi == -d * kStrongest) {
    angular_step = 0;
  } else {
    angular_step = r * static_cast<int>(sign(x));
  }
  phi = phi + angular_step;

  if (std::abs(phi) >= kStrongest) {
    r = -1;
    // Symmetry: 12 - ((phi + 24) mod 24) maps 7 to 5 and -7 to -5.
    phi = 2 * kStrongest - static_cast<int>(positive_mod(phi + 4 * kStrongest, 4 * kStrongest));
  }
  if (phi == 0 && in_safe_zone) {
    d = 1;
    r = 1;
    phi = 0;
  }
  s.gs_domain = d;
  s.gs_sys_response = r;
  s.gs_phi_idx = phi;
  s.mc = -penalty(phi, x);
}

// §6.7: heteroskedastic noise, subtracted.
void IbModel::update_consumption(IbState& s, IbRandom& rng) {
  const double e = s.oc - (25.0 * (s.mc - 1.0));
  s.c = e - (rng.standard_normal() * (1.0 + (0.005 * e)));
}

}  // namespace fuzzyrl::plants
