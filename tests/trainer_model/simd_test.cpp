// The rollout kernels' arithmetic: the vectorised tanh, logistic and sin/cos within
// their stated bounds (trainer/model/simd.hpp), the tile network against the Eigen
// forward pass, and the cart-pole column step: each rollout's values depend on that
// rollout alone.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "trainer/model/ib_model.hpp"
#include "trainer/model/simd.hpp"
#include "trainer/model/tile_mlp.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {
namespace {

using simd::kLanes;

// A native build (FUZZYRL_NATIVE, the default) compiles the vectors for the widest
// instruction set this CPU has: losing -march=native costs the fitness engine about
// 20x and changes no result, so only this check notices.
TEST(SimdBuild, ANativeBuildCompilesTheVectorsForThisCpu) {
#if defined(FUZZYRL_MARCH_NATIVE)
  __builtin_cpu_init();
#if !defined(__AVX512F__)
  EXPECT_FALSE(__builtin_cpu_supports("avx512f")) << "this CPU has AVX-512 but the build does not use it";
#endif
#if !defined(__AVX2__)
  EXPECT_FALSE(__builtin_cpu_supports("avx2")) << "this CPU has AVX2 but the build does not use it";
#endif
#if !defined(__FMA__)
  EXPECT_FALSE(__builtin_cpu_supports("fma")) << "this CPU has FMA but the build does not use it";
#endif
#else
  GTEST_SKIP() << "FUZZYRL_NATIVE is off (portable or sanitizer build)";
#endif
}

// Largest |f(x) - reference(x)| over x = lo, lo + step, ... < hi, in float lanes.
template <typename F, typename R>
double max_error(float lo, float hi, float step, F f, R reference) {
  double worst = 0;
  float buf[kLanes];
  float out[kLanes];
  for (float x0 = lo; x0 < hi; x0 += step * kLanes) {
    for (int l = 0; l < kLanes; ++l) buf[l] = x0 + step * static_cast<float>(l);
    simd::store(out, f(simd::load(buf)));
    for (int l = 0; l < kLanes; ++l) {
      worst = std::max(worst, std::abs(static_cast<double>(out[l]) - reference(static_cast<double>(buf[l]))));
    }
  }
  return worst;
}

TEST(Simd, TanhWithinItsBoundEverywhere) {
  auto tanh_f = [](simd::vf x) { return simd::tanh_f(x); };
  auto ref = [](double x) { return std::tanh(x); };
  EXPECT_LE(max_error(-12.0F, 12.0F, 1e-5F, tanh_f, ref), 3e-6);
  // Far out it is +-1 to float precision, and odd.
  EXPECT_LE(max_error(-1e30F, 1e30F, 1e27F, tanh_f, ref), 1e-6);
  float in[kLanes] = {0.0F, -0.0F, 1e-30F, -1e-30F, 0.5F, -0.5F, INFINITY, -INFINITY, NAN};
  float out[kLanes];
  simd::store(out, simd::tanh_f(simd::load(in)));
  EXPECT_EQ(out[0], 0.0F);
  EXPECT_EQ(out[4], -out[5]);
  EXPECT_NEAR(out[6], 1.0F, 1e-6F);
  EXPECT_NEAR(out[7], -1.0F, 1e-6F);
  EXPECT_TRUE(std::isnan(out[8]));
}

TEST(Simd, LogisticWithinItsBound) {
  EXPECT_LE(max_error(-30.0F, 30.0F, 1e-4F, [](simd::vf x) { return simd::logistic_f(x); },
                      [](double x) { return 1.0 / (1.0 + std::exp(-x)); }),
            2e-6);
}

TEST(Simd, SinCosWithinTheirBoundOnMinusPiToPi) {
  const float pi = 3.14159265F;
  auto sin_f = [](simd::vf x) {
    simd::vf s, c;
    simd::sincos_f(x, s, c);
    return s;
  };
  auto cos_f = [](simd::vf x) {
    simd::vf s, c;
    simd::sincos_f(x, s, c);
    return c;
  };
  EXPECT_LE(max_error(-pi, pi, 1e-6F, sin_f, [](double x) { return std::sin(x); }), 2e-7);
  EXPECT_LE(max_error(-pi, pi, 1e-6F, cos_f, [](double x) { return std::cos(x); }), 2e-7);
}

// The double version (the cart-pole equations model) to a few ulps of libm's.
TEST(Simd, SinCosDoubleWithinTheirBoundOnMinusPiToPi) {
  constexpr double pi = 3.141592653589793;
  double worst_sin = 0, worst_cos = 0;
  alignas(64) double x[simd::kLanesD], s[simd::kLanesD], c[simd::kLanesD];
  for (double x0 = -pi; x0 <= pi; x0 += 1e-5 * simd::kLanesD) {
    for (int l = 0; l < simd::kLanesD; ++l) x[l] = std::min(pi, x0 + 1e-5 * l);
    simd::vd vs, vc;
    simd::sincos_d(simd::load_d(x), vs, vc);
    simd::store_d(s, vs);
    simd::store_d(c, vc);
    for (int l = 0; l < simd::kLanesD; ++l) {
      worst_sin = std::max(worst_sin, std::abs(s[l] - std::sin(x[l])));
      worst_cos = std::max(worst_cos, std::abs(c[l] - std::cos(x[l])));
    }
  }
  EXPECT_LE(worst_sin, 5e-16);
  EXPECT_LE(worst_cos, 5e-16);
}

// Largest relative error of f against reference over a logarithmic sweep.
template <typename F, typename R>
double max_relative_error(const std::vector<float>& xs, F f, R reference) {
  double worst = 0;
  float buf[kLanes];
  float out[kLanes];
  for (std::size_t i0 = 0; i0 + kLanes <= xs.size(); i0 += kLanes) {
    for (int l = 0; l < kLanes; ++l) buf[l] = xs[i0 + static_cast<std::size_t>(l)];
    simd::store(out, f(simd::load(buf)));
    for (int l = 0; l < kLanes; ++l) {
      const double ref = reference(static_cast<double>(buf[l]));
      worst = std::max(worst, std::abs(static_cast<double>(out[l]) - ref) / std::max(std::abs(ref), 1e-30));
    }
  }
  return worst;
}

TEST(Simd, ExpAndLogWithinTheirBounds) {
  std::vector<float> xs;
  for (float x = -87.0F; x < 88.0F; x += 1e-4F) xs.push_back(x);
  EXPECT_LE(max_relative_error(xs, [](simd::vf x) { return simd::exp_f(x); }, [](double x) { return std::exp(x); }), 5e-7);
  std::vector<float> pos;
  for (float x = 1e-30F; x < 1e30F; x *= 1.0001F) pos.push_back(x);
  auto log_f = [](simd::vf x) { return simd::log_f(x); };
  EXPECT_LE(max_relative_error(pos, log_f, [](double x) { return std::log(x); }), 5e-7);
  EXPECT_LE(max_error(0.5F, 2.0F, 1e-6F, log_f, [](double x) { return std::log(x); }), 1e-7);
}

Network random_network(int inputs, std::vector<int> hidden, int outputs, OutputKind kind) {
  Network net = make_network(inputs, hidden, outputs, kind, 11);
  for (int i = 0; i < inputs; ++i) {
    net.in_mean(i) = 0.1F * static_cast<float>(i);
    net.in_scale(i) = 0.5F + 0.25F * static_cast<float>(i);
  }
  return net;
}

TEST(TileNetwork, MatchesTheEigenForwardPass) {
  for (const OutputKind kind : {OutputKind::kLinear, OutputKind::kLogistic}) {
    // 32-wide and 13-wide layers (row blocks of 8, 4, 1), 4 outputs.
    const Network net = random_network(6, {32, 13}, 4, kind);
    const FusedNetwork fused(net);
    const TileNetwork tile(fused);
    constexpr int kT = TileNetwork::kTile;
    MatrixF x = MatrixF::Random(6, kT) * 3.0F;
    std::vector<float> in(6 * kT), scratch(tile.scratch_floats()), out(4 * kT);
    for (int k = 0; k < 6; ++k) {
      for (int j = 0; j < kT; ++j) in[static_cast<std::size_t>(k * kT + j)] = x(k, j);
    }
    tile.forward_tile(in.data(), scratch.data(), out.data());
    MlpWorkspace ws(fused.max_width(), kT);
    MatrixF ref(4, kT);
    fused.forward(x, ws, ref);
    for (int r = 0; r < 4; ++r) {
      for (int j = 0; j < kT; ++j) EXPECT_NEAR(out[static_cast<std::size_t>(r * kT + j)], ref(r, j), 2e-5) << r << " " << j;
    }
  }
}

std::shared_ptr<const WorldModel> cart_model(bool joint, const char* reward) {
  nlohmann::json nets;
  if (joint) {
    Network net = random_network(6, {32, 32}, 4, OutputKind::kLinear);
    net.out_scale.setConstant(0.05F);
    nets["d_state"] = network_to_json(net);
  } else {
    for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) {
      Network net = random_network(6, {16, 16}, 1, OutputKind::kLinear);
      net.out_scale(0) = 0.05F;
      nets[n] = network_to_json(net);
    }
  }
  nets["goal"] = network_to_json(random_network(6, {8}, 1, OutputKind::kLogistic));
  const nlohmann::json j{{"format", kModelFormat},
                         {"format_version", kModelFormatVersion},
                         {"plant", "cartpole"},
                         {"networks", nets},
                         {"options",
                          {{"reward", reward},
                           {"support", {{"lo", {-4.0, -3.0, -1.0, -2.0}}, {"hi", {4.0, 3.0, 1.0, 2.0}}, {"mode", "absorb"}}}}}};
  return parse_world_model(j.dump(), "cart_model.json", "cartpole");
}

// n rollouts of varied states (some outside the support box, some near the goal).
std::vector<double> varied_states(int n) {
  std::vector<double> s(4 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / n;
    s[4 * i + 0] = -3.1 + 6.2 * u;
    s[4 * i + 1] = 4.0 * std::sin(7.0 * u);
    s[4 * i + 2] = 1.1 * std::cos(5.0 * u);
    s[4 * i + 3] = 1.5 * std::sin(3.0 * u);
  }
  return s;
}

TEST(CartpoleColumnStep, EachRolloutDependsOnItselfAlone) {
  for (const bool joint : {true, false}) {
    for (const char* reward : {"exact", "goal_gated", "goal_network"}) {
      const auto model = cart_model(joint, reward);
      ASSERT_TRUE(model->has_column_step());
      const int n = 77;  // two full tiles and a partial one
      const std::vector<double> states = varied_states(n);
      std::vector<double> actions(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) actions[static_cast<std::size_t>(i)] = -40.0 + 80.0 * i / n;
      auto ws = model->make_workspace(n);
      std::vector<double> next(states.size()), rewards(static_cast<std::size_t>(n));
      model->step(*ws, n, states.data(), actions.data(), next.data(), rewards.data());
      // Each rollout alone, at the start of a tile, gives the same values bit for bit.
      auto one = model->make_workspace(1);
      for (int i = 0; i < n; ++i) {
        std::vector<double> nx(4);
        double r = 0;
        model->step(*one, 1, &states[4 * static_cast<std::size_t>(i)], &actions[static_cast<std::size_t>(i)], nx.data(), &r);
        for (int v = 0; v < 4; ++v) EXPECT_EQ(nx[static_cast<std::size_t>(v)], next[4 * static_cast<std::size_t>(i) + static_cast<std::size_t>(v)]) << i;
        EXPECT_EQ(r, rewards[static_cast<std::size_t>(i)]) << i;
        EXPECT_EQ(model->absorbed(nx.data()), model->absorbed(&next[4 * static_cast<std::size_t>(i)]));
      }
      // States outside the box stay put with reward -1; the others move.
      int stuck = 0;
      for (int i = 0; i < n; ++i) {
        if (!model->absorbed(&states[4 * static_cast<std::size_t>(i)])) continue;
        ++stuck;
        EXPECT_EQ(rewards[static_cast<std::size_t>(i)], -1.0);
        EXPECT_EQ(next[4 * static_cast<std::size_t>(i)], states[4 * static_cast<std::size_t>(i)]);
      }
      EXPECT_GT(stuck, 0);
      EXPECT_LT(stuck, n);
    }
  }
}


// The IB window model's column step: each rollout's values depend on itself alone,
// the setpoint merged into one input gives the networks' values (to float rounding),
// and a window holding two setpoints takes the full network.
TEST(IbColumnStep, EachRolloutAloneAndTheSetpointMerge) {
  Network c = random_network(186, {64, 64}, 1, OutputKind::kLinear);
  Network f = random_network(186, {64, 64}, 1, OutputKind::kLinear);
  c.in_scale.setConstant(50.0F);
  f.in_scale.setConstant(50.0F);
  c.out_mean(0) = 100.0F;
  f.out_mean(0) = 50.0F;
  const auto model = make_ib_model(c, f, IbInputs::kWindow, 0);
  ASSERT_TRUE(model->has_column_step());
  ASSERT_EQ(model->column_shift(), 6U);
  const int n = 45;
  std::vector<double> states(180 * static_cast<std::size_t>(n)), actions(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double p = 10.0 + i;  // one setpoint per rollout, held at every lag...
    for (int lag = 0; lag < 30; ++lag) {
      double* o = &states[180 * static_cast<std::size_t>(i) + 6 * static_cast<std::size_t>(lag)];
      o[0] = 40 + 0.5 * lag + i;
      o[1] = 60 - 0.3 * lag;
      o[2] = 20 + 0.7 * i;
      o[3] = p;
      o[4] = 150 + 2.0 * lag;
      o[5] = 80 + lag;
    }
    for (int k = 0; k < 3; ++k) actions[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)] = -0.9 + 0.04 * i + 0.3 * k;
  }
  states[180 * 7 + 6 * 12 + 3] = 55.0;  // ...but rollout 7's window holds two
  auto ws = model->make_workspace(n);
  std::vector<double> next(states.size()), rewards(static_cast<std::size_t>(n));
  model->step(*ws, n, states.data(), actions.data(), next.data(), rewards.data());
  auto one = model->make_workspace(1);
  const FusedNetwork fc(c);
  const FusedNetwork ff(f);
  MlpWorkspace mws(64, 1);
  for (int i = 0; i < n; ++i) {
    std::vector<double> nx(180);
    double r = 0;
    const double* s = &states[180 * static_cast<std::size_t>(i)];
    model->step(*one, 1, s, &actions[3 * static_cast<std::size_t>(i)], nx.data(), &r);
    for (int v = 0; v < 180; ++v) EXPECT_EQ(nx[static_cast<std::size_t>(v)], next[180 * static_cast<std::size_t>(i) + static_cast<std::size_t>(v)]) << i;
    EXPECT_EQ(r, rewards[static_cast<std::size_t>(i)]) << i;
    // The window shifts by one observation.
    for (int v = 0; v < 174; ++v) EXPECT_EQ(nx[6 + static_cast<std::size_t>(v)], s[v]) << i;
    // c and f as the Eigen forward pass of the full 186 inputs gives them.
    MatrixF in(186, 1);
    ib_features(IbInputs::kWindow, 0, s, &actions[3 * static_cast<std::size_t>(i)], in.data());
    MatrixF oc(1, 1), of(1, 1);
    fc.forward(in, mws, oc);
    ff.forward(in, mws, of);
    EXPECT_NEAR(nx[4], std::max(0.0, static_cast<double>(oc(0, 0))), 2e-3 * std::abs(static_cast<double>(oc(0, 0))) + 1e-3) << i;
    EXPECT_NEAR(nx[5], std::max(0.0, static_cast<double>(of(0, 0))), 2e-3 * std::abs(static_cast<double>(of(0, 0))) + 1e-3) << i;
    EXPECT_EQ(nx[3], s[3]);
  }
}

// The IB features layout's column step (each observation's coc kept, the goldstone
// penalties in float) against the exact features (ib_features, what training uses)
// through the Eigen forward pass: c and f agree to float rounding, and each rollout
// depends on itself alone.
TEST(IbColumnStep, FeaturesAgreeWithTheExactFeatures) {
  const int lags = 10;
  const int inputs = ib_network_inputs(IbInputs::kFeatures, lags);
  Network c = random_network(inputs, {64, 64}, 1, OutputKind::kLinear);
  Network f = random_network(inputs, {64, 64}, 1, OutputKind::kLinear);
  c.out_mean(0) = 20.0F;
  c.out_scale(0) = 10.0F;
  f.out_mean(0) = 0.5F;
  f.out_scale(0) = 0.2F;
  const auto model = make_ib_model(c, f, IbInputs::kFeatures, lags);
  ASSERT_TRUE(model->has_column_step());
  const int n = 40;
  std::vector<double> states(180 * static_cast<std::size_t>(n)), actions(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int lag = 0; lag < 30; ++lag) {
      double* o = &states[180 * static_cast<std::size_t>(i) + 6 * static_cast<std::size_t>(lag)];
      o[0] = 10 + 2.0 * i + 0.7 * lag;  // v
      o[1] = 90 - 1.5 * i + 0.4 * lag;  // g
      o[2] = 5.0 * ((i + lag) % 20);    // h: he spans the penalties' inner and outer parts
      o[3] = 20 + i;                    // p
      o[4] = 180 + 3.0 * lag + i;       // c
      o[5] = 60 + lag - 0.5 * i;        // f
    }
    for (int k = 0; k < 3; ++k) actions[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(k)] = std::sin(0.3 * i + k);
  }
  auto ws = model->make_workspace(n);
  std::vector<double> next(states.size()), rewards(static_cast<std::size_t>(n));
  model->step(*ws, n, states.data(), actions.data(), next.data(), rewards.data());
  auto one = model->make_workspace(1);
  const FusedNetwork fc(c);
  const FusedNetwork ff(f);
  MlpWorkspace mws(64, 1);
  int unclamped = 0;
  for (int i = 0; i < n; ++i) {
    const double* s = &states[180 * static_cast<std::size_t>(i)];
    const double* a = &actions[3 * static_cast<std::size_t>(i)];
    std::vector<double> nx(180);
    double r = 0;
    model->step(*one, 1, s, a, nx.data(), &r);
    for (int v = 0; v < 180; ++v) EXPECT_EQ(nx[static_cast<std::size_t>(v)], next[180 * static_cast<std::size_t>(i) + static_cast<std::size_t>(v)]) << i;
    MatrixF in(inputs, 1);
    ib_features(IbInputs::kFeatures, lags, s, a, in.data());
    MatrixF oc(1, 1), of(1, 1);
    fc.forward(in, mws, oc);
    ff.forward(in, mws, of);
    const double oc_next = ib_operational_cost(s, -1);
    const double vn = nx[0], gn = nx[1];
    const double fb = ib_basic_fatigue(vn, gn);
    const double want_c = oc_next + std::clamp(static_cast<double>(oc(0, 0)), 0.0, 25.0 * (1.0 + 1.2303));
    const double want_f = std::clamp((fb + 1.0) * static_cast<double>(of(0, 0)), fb / 3.0, fb);
    // The residual above oc (the network's part) to float rounding of the inputs.
    EXPECT_NEAR(nx[4] - oc_next, want_c - oc_next, 1e-3) << i;
    EXPECT_NEAR(nx[5], want_f, 1e-5 * std::abs(want_f) + 1e-9) << i;
    EXPECT_GE(nx[4], oc_next) << i;
    EXPECT_EQ(r, -nx[4] - 3.0 * nx[5]) << i;
    const double residual = static_cast<double>(oc(0, 0));
    const double ratio = static_cast<double>(of(0, 0));
    if (residual > 0.0 && residual < 55.0 && (fb + 1.0) * ratio > fb / 3.0 && (fb + 1.0) * ratio < fb) ++unclamped;
  }
  // The networks' outputs, not only the bands, were compared.
  EXPECT_GT(unclamped, n / 4);
}

}  // namespace
}  // namespace fuzzyrl::trainer
