// Cart-pole on Bullet: a btMultiBody with a fixed base, the cart on a prismatic
// joint along +x, the pole on a revolute joint on the cart, gravity along -y. Joint 0
// position/velocity are (rho, rho_dot), joint 1 (theta, theta_dot).
#include "plants/cartpole/cartpole_plant.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btMatrix3x3.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "plants/random.hpp"

namespace fuzzyrl::plants {
namespace {

constexpr int kCartJoint = 0;
constexpr int kPoleJoint = 1;

// One uniform draw in [0, 1) from a seed: the reset needs a single number, and our
// own mixer keeps it identical on every platform.
double unit_from_seed(std::uint64_t seed) { return unit_from_bits(splitmix64(seed)); }

void require_positive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("cartpole: ") + field + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

double wrap_angle(double angle) {
  constexpr double kPi = std::numbers::pi;
  if (angle >= -kPi && angle <= kPi) return angle;
  return std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
}

// A state owns its own btMultiBody: Bullet's articulated-body algorithm (ABA) writes
// into the body's internal buffers, so the body is per-state workspace, and one per
// state is what lets independent states step on different threads. No Bullet world
// is used: btMultiBodyDynamicsWorld's RK4 path allocates three arrays per substep,
// so the state runs the same classic RK4 itself over Bullet's ABA, with scratch
// arrays sized once. For prismatic and revolute joints, Bullet's position update
// is q += h * qd, which is what the stages below do.
class CartPoleState final : public PlantState {
 public:
  explicit CartPoleState(const CartPoleParams& params) : params_(params) { build_body(params); }

  // Sets the joint state (the state of record lives in q_/qd_; the body mirrors it).
  void set(double theta, double theta_dot, double rho, double rho_dot) {
    q_ = {rho, theta};
    qd_ = {rho_dot, theta_dot};
  }
  double theta() const { return q_[1]; }
  double theta_dot() const { return qd_[1]; }
  double rho() const { return q_[0]; }
  double rho_dot() const { return qd_[0]; }
  void wrap_theta() { q_[1] = wrap_angle(q_[1]); }

  // Advances one control period under `force` (already clipped).
  void advance(double force) {
    // External loads are held constant over the control period: Bullet keeps
    // applied forces until cleared, across every ABA evaluation.
    body_->clearForcesAndTorques();
    body_->addJointTorque(kCartJoint, force);
    for (int link = 0; link < 2; ++link) {
      body_->addLinkForce(link, btVector3(0, -params_.gravity * body_->getLinkMass(link), 0));
    }
    const double h = params_.control_period / params_.substeps;
    for (int i = 0; i < params_.substeps; ++i) rk4_substep(h);
    body_->clearForcesAndTorques();
  }

 private:
  using Vec2 = std::array<double, 2>;

  // Joint accelerations at (q, qd) from Bullet's ABA (fixed base: no base motion).
  Vec2 accelerations(const Vec2& q, const Vec2& qd) {
    for (int j = 0; j < 2; ++j) {
      body_->setJointPos(j, q[static_cast<std::size_t>(j)]);  // also refreshes the link's cached transform
      body_->setJointVel(j, qd[static_cast<std::size_t>(j)]);
    }
    body_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r_, scratch_v_, scratch_m_, false,
                                                                false, false);
    // The ABA writes [base angular (3), base linear (3), joint accelerations] at
    // scratch_r[dof_count].
    const int joint_acc = body_->getNumDofs() + 6;
    return {scratch_r_[joint_acc + kCartJoint], scratch_r_[joint_acc + kPoleJoint]};
  }

  void rk4_substep(double h) {
    const Vec2 q0 = q_, qd0 = qd_;
    const Vec2 a0 = accelerations(q0, qd0);
    const Vec2 q1 = axpy(q0, 0.5 * h, qd0), qd1 = axpy(qd0, 0.5 * h, a0);
    const Vec2 a1 = accelerations(q1, qd1);
    const Vec2 q2 = axpy(q0, 0.5 * h, qd1), qd2 = axpy(qd0, 0.5 * h, a1);
    const Vec2 a2 = accelerations(q2, qd2);
    const Vec2 q3 = axpy(q0, h, qd2), qd3 = axpy(qd0, h, a2);
    const Vec2 a3 = accelerations(q3, qd3);
    for (std::size_t j = 0; j < 2; ++j) {
      q_[j] = q0[j] + h / 6.0 * (qd0[j] + 2.0 * qd1[j] + 2.0 * qd2[j] + qd3[j]);
      qd_[j] = qd0[j] + h / 6.0 * (a0[j] + 2.0 * a1[j] + 2.0 * a2[j] + a3[j]);
    }
  }

  static Vec2 axpy(const Vec2& x, double a, const Vec2& y) { return {x[0] + a * y[0], x[1] + a * y[1]}; }

  void build_body(const CartPoleParams& p) {
    const double rod_inertia = p.pole_mass * p.half_length * p.half_length / 3.0;  // m (2l)^2 / 12
    body_ = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
    // The cart never rotates, so its inertia does not enter the dynamics.
    body_->setupPrismatic(kCartJoint, p.cart_mass, btVector3(1, 1, 1), -1, btQuaternion::getIdentity(),
                          btVector3(1, 0, 0), btVector3(0, 0, 0), btVector3(0, 0, 0), true);
    // Axis -z: a positive joint angle turns +y (up) towards +x, i.e. theta > 0 leans
    // the pole towards +rho as in the analytic model. Only the inertia about the
    // axis matters for this planar motion; the along-rod one is kept small but
    // non-zero so the mass matrix stays regular.
    body_->setupRevolute(kPoleJoint, p.pole_mass, btVector3(rod_inertia, 1e-3 * rod_inertia, rod_inertia),
                         kCartJoint, btQuaternion::getIdentity(), btVector3(0, 0, -1), btVector3(0, 0, 0),
                         btVector3(0, p.half_length, 0), true);
    body_->finalizeMultiDof();
    // Bullet's defaults damp (0.04) and clamp joint velocities (100): the plant has
    // neither.
    body_->setLinearDamping(0);
    body_->setAngularDamping(0);
    body_->setCanSleep(false);
    body_->setHasSelfCollision(false);
    body_->setMaxCoordinateVelocity(std::numeric_limits<double>::max());
    // Size the ABA scratch arrays once (it resizes them to its needs on every call;
    // a resize within capacity does not allocate).
    accelerations(q_, qd_);
  }

  CartPoleParams params_;
  std::unique_ptr<btMultiBody> body_;
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
  Vec2 q_{0, 0};   // rho, theta
  Vec2 qd_{0, 0};  // rho_dot, theta_dot
};

namespace {

CartPoleState& as_cartpole(PlantState& state) {
  auto* s = dynamic_cast<CartPoleState*>(&state);
  if (s == nullptr) throw std::invalid_argument("cartpole: state was not made by CartPolePlant::make_state()");
  return *s;
}

const CartPoleState& as_cartpole(const PlantState& state) {
  auto* s = dynamic_cast<const CartPoleState*>(&state);
  if (s == nullptr) throw std::invalid_argument("cartpole: state was not made by CartPolePlant::make_state()");
  return *s;
}

void read_joints(const CartPoleState& s, std::span<double> out) {
  out[kTheta] = wrap_angle(s.theta());
  out[kThetaDot] = s.theta_dot();
  out[kRho] = s.rho();
  out[kRhoDot] = s.rho_dot();
}

}  // namespace

CartPolePlant::CartPolePlant(const CartPoleParams& params) : params_(params) {
  require_positive(params.cart_mass, "cart_mass");
  require_positive(params.pole_mass, "pole_mass");
  require_positive(params.half_length, "half_length");
  require_positive(params.gravity, "gravity");
  require_positive(params.control_period, "control_period");
  require_positive(params.max_force, "max_force");
  require_positive(params.goal_angle, "goal_angle");
  require_positive(params.goal_position, "goal_position");
  if (params.substeps < 1) {
    throw std::invalid_argument("cartpole: substeps must be >= 1, got " + std::to_string(params.substeps));
  }
  // Nominal ranges (for scaling, never enforced): the paper's random-force data
  // sets reach |theta_dot| ~ 16, |rho| ~ 11, |rho_dot| ~ 9.5 over seeds 1-6
  // (docs/notes/cartpole.md).
  observation_ranges_ = {{-std::numbers::pi, std::numbers::pi}, {-20.0, 20.0}, {-15.0, 15.0}, {-12.0, 12.0}};
  action_ranges_ = {{-params.max_force, params.max_force}};
}

std::unique_ptr<PlantState> CartPolePlant::make_state() const { return std::make_unique<CartPoleState>(params_); }

void CartPolePlant::reset(PlantState& state, std::uint64_t seed) const {
  const double theta = -std::numbers::pi + 2.0 * std::numbers::pi * unit_from_seed(seed);
  as_cartpole(state).set(theta, 0, 0, 0);
}

void CartPolePlant::get_full_state(const PlantState& state, std::span<double> out) const {
  if (out.size() != 4) throw std::invalid_argument("cartpole: full state needs 4 values, got " + std::to_string(out.size()));
  const CartPoleState& s = as_cartpole(state);
  // The raw state (after a step theta is already wrapped).
  out[kTheta] = s.theta();
  out[kThetaDot] = s.theta_dot();
  out[kRho] = s.rho();
  out[kRhoDot] = s.rho_dot();
}

void CartPolePlant::set_full_state(PlantState& state, std::span<const double> in, std::uint64_t /*seed*/) const {
  if (in.size() != 4) {
    throw std::invalid_argument("cartpole: full state needs 4 values (theta, theta_dot, rho, rho_dot), got " +
                                std::to_string(in.size()));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (!std::isfinite(in[i])) {
      throw std::invalid_argument("cartpole: full state entry " + observation_names_[i] + " is not finite (" +
                                  std::to_string(in[i]) + ")");
    }
  }
  as_cartpole(state).set(in[kTheta], in[kThetaDot], in[kRho], in[kRhoDot]);
}

void CartPolePlant::observe(const PlantState& state, std::span<double> observation) const {
  if (observation.size() < 4) {
    throw std::invalid_argument("cartpole: observe() needs a buffer of 4, got " + std::to_string(observation.size()));
  }
  read_joints(as_cartpole(state), observation);
}

double CartPolePlant::reward_of(std::span<const double> observation) const {
  const bool inside =
      std::abs(observation[kTheta]) < params_.goal_angle && std::abs(observation[kRho]) < params_.goal_position;
  return inside ? 0.0 : -1.0;
}

StepResult CartPolePlant::step(PlantState& state, std::span<const double> action,
                               std::span<double> observation) const {
  if (action.size() != 1 || !std::isfinite(action[0])) return {StepStatus::kInvalidAction, 0.0};
  // A too-small output buffer is a caller bug, not bad data: an always-on check.
  if (observation.size() < 4) {
    throw std::invalid_argument("cartpole: step() needs an observation buffer of 4, got " +
                                std::to_string(observation.size()));
  }
  CartPoleState& s = as_cartpole(state);
  s.advance(std::clamp(action[0], -params_.max_force, params_.max_force));
  // Keep the angle wrapped so the observation is the complete state.
  s.wrap_theta();
  read_joints(s, observation);
  return {StepStatus::kOk, reward_of(observation)};
}

std::unique_ptr<Plant> make_cartpole_plant() { return std::make_unique<CartPolePlant>(); }
std::unique_ptr<Plant> make_cartpole_plant(const CartPoleParams& params) {
  return std::make_unique<CartPolePlant>(params);
}

}  // namespace fuzzyrl::plants
