#include "trainer/model/cartpole_equations.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "plants/cartpole/cartpole_plant.hpp"
#include "trainer/model/simd.hpp"

namespace fuzzyrl::trainer {
namespace {

using simd::vd;
using simd::vm;
constexpr int kD = simd::kLanesD;
constexpr double kPi = 3.141592653589793;

class EquationsWorkspace final : public ModelWorkspace {
 public:
  explicit EquationsWorkspace(int capacity)
      : capacity_(capacity),
        columns(static_cast<std::size_t>(5 * capacity)),
        absorbed(static_cast<std::size_t>(capacity)) {}
  int capacity() const override { return capacity_; }
  int capacity_;
  std::vector<double> columns;  // step(): the 4 state variables, then the force
  std::vector<unsigned char> absorbed;
};

// Into [-pi, pi] as the plant's std::remainder(a, 2 pi) does (exact for |a| < 3 pi, by
// Sterbenz' lemma); a lane further out (a start state given so) is wrapped on its own.
vd wrap_d(vd a) {
  a = a > kPi ? a - 2.0 * kPi : (a < -kPi ? a + 2.0 * kPi : a);
  const vm out = simd::abs_d(a) > kPi;
  bool any = false;
  for (int l = 0; l < kD; ++l) any = any || out[l] != 0;
  if (any) {
    for (int l = 0; l < kD; ++l) {
      if (out[l] != 0) a[l] = std::remainder(a[l], 2.0 * kPi);
    }
  }
  return a;
}

class CartpoleEquationsModel final : public WorldModel {
 public:
  explicit CartpoleEquationsModel(int substeps) : substeps_(substeps) {
    if (substeps < 1 || substeps > 1000) {
      throw std::invalid_argument("substeps must be in 1..1000, got " + std::to_string(substeps));
    }
  }

  const std::string& plant() const override { return plant_; }
  std::size_t state_size() const override { return 4; }
  std::size_t action_size() const override { return 1; }
  std::vector<std::string> predicted() const override { return {"theta", "theta_dot", "rho", "rho_dot", "goal"}; }

  std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const override {
    return std::make_unique<EquationsWorkspace>(capacity);
  }

  void step(ModelWorkspace& base, int n, const double* states, const double* actions, double* next,
            double* rewards) const override {
    auto& ws = static_cast<EquationsWorkspace&>(base);
    const auto cap = static_cast<std::size_t>(ws.capacity());
    double* vars[4];
    for (std::size_t v = 0; v < 4; ++v) vars[v] = ws.columns.data() + v * cap;
    double* force = ws.columns.data() + 4 * cap;
    for (int i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < 4; ++v) vars[v][i] = states[4 * i + static_cast<int>(v)];
      force[i] = actions[i];
    }
    const double* forces = force;
    step_columns(ws, n, vars, &forces, rewards, ws.absorbed.data());
    for (int i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < 4; ++v) next[4 * i + static_cast<int>(v)] = vars[v][i];
    }
  }

  bool in_goal(const double* s) const override {
    return std::abs(s[0]) < params_.goal_angle && std::abs(s[2]) < params_.goal_position;
  }

  // Per substep four derivatives, each a sin and cos (~45 operations) and ~20 more.
  double flops_per_step() const override { return substeps_ * 4.0 * 65.0; }

  bool has_column_step() const override { return true; }

  void step_columns(ModelWorkspace& /*ws*/, int n, double* const* vars, const double* const* actions, double* rewards,
                    unsigned char* absorbed) const override {
    const double h = params_.control_period / substeps_;
    const vd max_force = simd::splat_d(params_.max_force);
    for (int i0 = 0; i0 < n; i0 += kD) {
      const int m = std::min(kD, n - i0);
      // A partial last group of lanes goes through a copy padded with zeros.
      alignas(64) double pad[5][kD] = {};
      const double* in[5];
      for (int v = 0; v < 4; ++v) in[v] = vars[v] + i0;
      in[4] = actions[0] + i0;
      if (m < kD) {
        for (int v = 0; v < 5; ++v) {
          std::copy_n(in[v], m, pad[v]);
          in[v] = pad[v];
        }
      }
      vd th = simd::load_d(in[0]), om = simd::load_d(in[1]), x = simd::load_d(in[2]), xv = simd::load_d(in[3]);
      const vd f0 = simd::load_d(in[4]);
      // Clamped as the plant clamps; NaN passes through (the plant would not make it finite either).
      const vd f = f0 > max_force ? max_force : (f0 < -max_force ? -max_force : f0);
      for (int k = 0; k < substeps_; ++k) {
        vd a1, w1, a2, w2, a3, w3, a4, w4;
        accelerations(th, om, f, a1, w1);
        accelerations(th + 0.5 * h * om, om + 0.5 * h * a1, f, a2, w2);
        accelerations(th + 0.5 * h * (om + 0.5 * h * a1), om + 0.5 * h * a2, f, a3, w3);
        accelerations(th + h * (om + 0.5 * h * a2), om + h * a3, f, a4, w4);
        // The four stages of (theta, theta_dot, rho, rho_dot): the angle's slopes are the
        // stages' theta_dot, the position's their rho_dot.
        const vd om2 = om + 0.5 * h * a1, om3 = om + 0.5 * h * a2, om4 = om + h * a3;
        const vd xv2 = xv + 0.5 * h * w1, xv3 = xv + 0.5 * h * w2, xv4 = xv + h * w3;
        th = th + h / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4);
        x = x + h / 6.0 * (xv + 2.0 * xv2 + 2.0 * xv3 + xv4);
        om = om + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        xv = xv + h / 6.0 * (w1 + 2.0 * w2 + 2.0 * w3 + w4);
      }
      th = wrap_d(th);
      const vm inside = (simd::abs_d(th) < params_.goal_angle) & (simd::abs_d(x) < params_.goal_position);
      const vd reward = inside ? simd::splat_d(0.0) : simd::splat_d(-1.0);
      alignas(64) double out[5][kD];
      simd::store_d(out[0], th);
      simd::store_d(out[1], om);
      simd::store_d(out[2], x);
      simd::store_d(out[3], xv);
      simd::store_d(out[4], reward);
      for (int v = 0; v < 4; ++v) std::copy_n(out[v], m, vars[v] + i0);
      std::copy_n(out[4], m, rewards + i0);
      std::fill_n(absorbed + i0, m, static_cast<unsigned char>(0));  // the equations hold everywhere
    }
  }

  nlohmann::json networks_json() const override { return nlohmann::json::object(); }
  nlohmann::json options_json() const override { return {{"dynamics", "equations"}, {"substeps", substeps_}}; }

 private:
  // theta_ddot and rho_ddot of the textbook cart-pole with a uniform rod (the
  // reference of tests/plants_cartpole/analytic_cartpole.hpp).
  void accelerations(vd theta, vd theta_dot, vd force, vd& theta_ddot, vd& rho_ddot) const {
    const double total_mass = params_.cart_mass + params_.pole_mass;
    const double ml = params_.pole_mass * params_.half_length;
    vd sin_t, cos_t;
    simd::sincos_d(wrap_d(theta), sin_t, cos_t);
    const vd w2 = theta_dot * theta_dot;
    theta_ddot = (total_mass * params_.gravity * sin_t - cos_t * (force + ml * w2 * sin_t)) /
                 ((4.0 / 3.0) * total_mass * params_.half_length - ml * cos_t * cos_t);
    rho_ddot = (force + ml * (w2 * sin_t - theta_ddot * cos_t)) / total_mass;
  }

  plants::CartPoleParams params_;  // the plant's constants (the paper's / CLSquare's)
  int substeps_;
  std::string plant_ = "cartpole";
};

}  // namespace

std::unique_ptr<WorldModel> make_cartpole_equations_model(int substeps) {
  return std::make_unique<CartpoleEquationsModel>(substeps);
}

}  // namespace fuzzyrl::trainer
