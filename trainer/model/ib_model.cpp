// The Industrial Benchmark world model: input layouts, step, training, file.
#include "trainer/model/ib_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <thread>

#include "plants/ib/ib.hpp"
#include "plants/ib/ib_steering.hpp"
#include "trainer/model/simd.hpp"
#include "trainer/model/tile_mlp.hpp"
#include "trainer/seeds.hpp"

namespace fuzzyrl::trainer {
namespace {

constexpr int kWindowInputs = kIbWindowSize + 3 + 3;  // legacy: window, action, new steerings
// Features layout (see ib_model.hpp): offsets of the blocks.
constexpr int kFSteer = 0;                   // v, g, h at lags 0..29: 3k + j
constexpr int kFP = 3 * kIbHistoryLen;       // p
constexpr int kFAction = kFP + 1;            // clipped action (3)
constexpr int kFNew = kFAction + 3;          // new v, g, h (3)
constexpr int kFHe = kFNew + 3;              // new effective shift
constexpr int kFLogOc = kFHe + 1;            // log of the next step's delayed operational cost
constexpr int kFFb = kFLogOc + 1;            // next basic fatigue
constexpr int kFPenalty = kFFb + 1;          // P_j(he), j = 0..12
constexpr int kFLags = kFPenalty + 13;       // (c_k - oc_k, f_k / (fb_k + 1)) for k < lags
// Bounds of the noise-free consumption above oc: 25 (1 + P), P in [-1, 1.2302]
// over |he| <= 1.5 (IB_SPEC.md §6.7, §7), rounded outwards.
constexpr double kResidualMax = 25.0 * (1.0 + 1.2303);
// Convolution weights of the operational cost, oldest first: lags 9..5 of its
// observation (IB_SPEC.md §2, §6.5: the reference's truncated decimals, sum 0.99999).
constexpr std::array<double, 5> kConv{0.11111, 0.22222, 0.33333, 0.22222, 0.11111};

const std::array<const char*, 3> kActions{"delta_v", "delta_g", "delta_h"};

int column(const plants::Dataset& d, const std::string& name) {
  const int c = d.column(name);
  if (c < 0) throw std::runtime_error("data set has no column '" + name + "'");
  return c;
}

// The benchmark's goldstone penalty shapes (plants::IbModel is const after
// construction; one shared instance).
const plants::IbModel& goldstone() {
  static const plants::IbModel model(true);
  return model;
}

double coc_of(const double* window, int lag) {
  const double* o = window + kIbObsCount * lag;
  return std::exp((((2.0 * o[3]) + (2.5 * o[1])) + (4.0 * o[0])) / 100.0);
}

// The values of the features layout the step needs again after the networks.
struct Derived {
  double oc_next = 0;
  double fb_next = 0;
};

// Features layout of one state into `out`; returns oc and fb of the next step.
Derived features(int lags, const double* w, const double* action, float* out) {
  std::array<double, kIbHistoryLen> coc{};
  const int coc_lags = std::min(kIbHistoryLen, lags + 9);
  for (int k = 0; k < std::max(coc_lags, 9); ++k) coc[static_cast<std::size_t>(k)] = coc_of(w, k);
  auto oc_at = [&](int lag) {  // lag -1: the next step
    double s = 0;
    for (int i = 0; i < 5; ++i) s += kConv[static_cast<std::size_t>(i)] * coc[static_cast<std::size_t>(lag + 9 - i)];
    return s;
  };
  for (int k = 0; k < kIbHistoryLen; ++k) {
    for (int j = 0; j < 3; ++j) out[kFSteer + 3 * k + j] = static_cast<float>(w[kIbObsCount * k + j]);
  }
  const double p = w[3];
  out[kFP] = static_cast<float>(p);
  const double a0 = std::clamp(action[0], -1.0, 1.0);
  const double a1 = std::clamp(action[1], -1.0, 1.0);
  const double a2 = std::clamp(action[2], -1.0, 1.0);
  out[kFAction + 0] = static_cast<float>(a0);
  out[kFAction + 1] = static_cast<float>(a1);
  out[kFAction + 2] = static_cast<float>(a2);
  const double v = plants::ib_next_velocity(w[0], a0);
  const double g = plants::ib_next_gain(w[1], a1);
  const double h = plants::ib_next_shift(w[2], a2);
  out[kFNew + 0] = static_cast<float>(v);
  out[kFNew + 1] = static_cast<float>(g);
  out[kFNew + 2] = static_cast<float>(h);
  const double he = plants::ib_effective_shift(h, p);
  out[kFHe] = static_cast<float>(he);
  Derived d;
  d.oc_next = oc_at(-1);
  d.fb_next = ib_basic_fatigue(v, g);
  out[kFLogOc] = static_cast<float>(std::log(d.oc_next));
  out[kFFb] = static_cast<float>(d.fb_next);
  const plants::IbModel& gs = goldstone();
  for (int j = 0; j < 13; ++j) out[kFPenalty + j] = static_cast<float>(gs.penalty(j - 6, he));
  for (int k = 0; k < lags; ++k) {
    const double* o = w + kIbObsCount * k;
    out[kFLags + 2 * k] = static_cast<float>(o[4] - oc_at(k));
    out[kFLags + 2 * k + 1] = static_cast<float>(o[5] / (ib_basic_fatigue(o[0], o[1]) + 1.0));
  }
  return d;
}

void window_inputs(const double* window, const double* action, float* in) {
  for (int j = 0; j < kIbWindowSize; ++j) in[j] = static_cast<float>(window[j]);
  const double a0 = std::clamp(action[0], -1.0, 1.0);
  const double a1 = std::clamp(action[1], -1.0, 1.0);
  const double a2 = std::clamp(action[2], -1.0, 1.0);
  in[kIbWindowSize + 0] = static_cast<float>(a0);
  in[kIbWindowSize + 1] = static_cast<float>(a1);
  in[kIbWindowSize + 2] = static_cast<float>(a2);
  in[kIbWindowSize + 3] = static_cast<float>(plants::ib_next_velocity(window[0], a0));
  in[kIbWindowSize + 4] = static_cast<float>(plants::ib_next_gain(window[1], a1));
  in[kIbWindowSize + 5] = static_cast<float>(plants::ib_next_shift(window[2], a2));
}

constexpr int kTile = TileNetwork::kTile;
// Features layout: column values per lag (v, g, h, p, c, f and that observation's coc).
constexpr int kFeatureStride = kIbObsCount + 1;

class IbWorkspace final : public ModelWorkspace {
 public:
  IbWorkspace(int capacity, int inputs, int merged_inputs, std::size_t scratch_floats, std::size_t column_values)
      : capacity_(capacity),
        columns((column_values + 3) * static_cast<std::size_t>(capacity)),
        var(column_values),
        act(3),
        absorbed(static_cast<std::size_t>(capacity)),
        column(static_cast<std::size_t>(inputs)),
        in(static_cast<std::size_t>(inputs) * kTile),
        merged(static_cast<std::size_t>(merged_inputs) * kTile),
        scratch(scratch_floats) {}
  int capacity() const override { return capacity_; }
  int capacity_;
  // step() of the window layout: the states and actions transposed into columns.
  std::vector<double> columns;
  std::vector<double*> var;
  std::vector<double*> act;
  std::vector<unsigned char> absorbed;
  std::vector<float> column;  // one state's network inputs
  std::vector<float> in;      // a tile of them (rows of kTile)
  std::vector<float> merged;  // window layout: the tile with the setpoint once
  std::vector<float> scratch;
  std::array<float, kTile> c{}, f{}, c_full{}, f_full{};
  std::array<Derived, kTile> derived{};
  std::array<bool, kTile> setpoint_held{};  // window layout: every lag's p equal
};

// The window layout's first layer when the setpoint p is the same at every lag (as in
// every state the model steps from data: the benchmark holds p and the model keeps
// it): the 30 p columns summed into the one of lag 0, so a step multiplies 157 inputs
// instead of 186. `kept` maps each kept input to its place in the full input vector.
std::vector<Layer> merge_setpoint(const std::vector<Layer>& layers, std::vector<int>& kept) {
  std::vector<Layer> out = layers;
  const Layer& first = layers.front();
  kept.clear();
  for (int k = 0; k < static_cast<int>(first.weight.cols()); ++k) {
    const bool lagged_p = k < kIbWindowSize && k % kIbObsCount == 3 && k >= kIbObsCount;
    if (!lagged_p) kept.push_back(k);
  }
  Layer& m = out.front();
  m.weight.resize(first.weight.rows(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t j = 0; j < kept.size(); ++j) m.weight.col(static_cast<Eigen::Index>(j)) = first.weight.col(kept[j]);
  // p at lag 0 is kept input 3; add the other lags' weights to it, oldest last.
  for (int lag = 1; lag < kIbHistoryLen; ++lag) m.weight.col(3) += first.weight.col(kIbObsCount * lag + 3);
  return out;
}

double flops_of(const std::vector<Layer>& layers) {
  double f = 0.0;
  for (const Layer& l : layers) f += 2.0 * static_cast<double>(l.weight.size()) + static_cast<double>(l.bias.size());
  return f;
}

class IbWorldModel final : public WorldModel {
 public:
  IbWorldModel(Network c, Network f, IbInputs inputs, int lags)
      : c_(std::move(c)), f_(std::move(f)), inputs_(inputs), lags_(inputs == IbInputs::kWindow ? 0 : lags) {
    if (inputs_ == IbInputs::kFeatures && (lags_ < 0 || lags_ > kIbMaxFeedbackLags)) {
      throw std::runtime_error("lags: " + std::to_string(lags) + " is not in [0, " + std::to_string(kIbMaxFeedbackLags) + "]");
    }
    check_shape(c_, "c");
    check_shape(f_, "f");
    (void)goldstone();  // built here, not in the first step (which must not allocate)
    const FusedNetwork fused_c(c_);
    const FusedNetwork fused_f(f_);
    tile_c_ = TileNetwork(fused_c);
    tile_f_ = TileNetwork(fused_f);
    scratch_ = std::max(tile_c_.scratch_floats(), tile_f_.scratch_floats());
    for (int j = 0; j < 13; ++j) {
      const plants::IbModel::PenaltyShape& g = goldstone().penalty_shape(j - 6);
      penalty_[static_cast<std::size_t>(j)] = PenaltyF{static_cast<float>(g.ao), static_cast<float>(g.am),
                                                       static_cast<float>(g.ex), static_cast<float>(g.sc),
                                                       static_cast<float>(g.am / g.ao),
                                                       static_cast<float>(-plants::IbModel::penalty_an()),
                                                       static_cast<float>(plants::IbModel::penalty_bn()),
                                                       static_cast<float>(plants::IbModel::penalty_kn() * g.sn)};
    }
    if (inputs_ == IbInputs::kWindow) {
      const std::vector<Layer> mc = merge_setpoint(fused_c.layers(), kept_);
      const std::vector<Layer> mf = merge_setpoint(fused_f.layers(), kept_);
      merged_c_ = TileNetwork(mc, OutputKind::kLinear, flops_of(mc));
      merged_f_ = TileNetwork(mf, OutputKind::kLinear, flops_of(mf));
    }
  }

  const std::string& plant() const override { return plant_; }
  std::size_t state_size() const override { return kIbWindowSize; }
  std::size_t action_size() const override { return 3; }
  std::vector<std::string> predicted() const override { return {"c", "f", "reward"}; }
  IbInputs inputs() const { return inputs_; }
  int lags() const { return lags_; }

  std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const override {
    return std::make_unique<IbWorkspace>(capacity, ib_network_inputs(inputs_, lags_), static_cast<int>(kept_.size()),
                                         scratch_, column_state_size());
  }

  // Both layouts step in columns (step() transposes into them). The features layout
  // keeps a seventh value per lag, that observation's coc = exp((2p + 2.5g + 4v) / 100),
  // computed once when the observation enters the window instead of at every step for
  // every lag the features read.
  bool has_column_step() const override { return true; }
  std::size_t column_shift() const override { return static_cast<std::size_t>(per_lag()); }
  std::size_t column_state_size() const override { return static_cast<std::size_t>(per_lag() * kIbHistoryLen); }
  std::size_t column_of(std::size_t v) const override {
    return static_cast<std::size_t>(per_lag()) * (v / kIbObsCount) + v % kIbObsCount;
  }
  void init_columns(int n, double* const* vars) const override {
    if (inputs_ == IbInputs::kWindow) return;
    for (int lag = 0; lag < kIbHistoryLen; ++lag) {
      double* const* o = vars + kFeatureStride * lag;
      for (int i = 0; i < n; ++i) o[6][i] = coc_of_values(o[0][i], o[1][i], o[3][i]);
    }
  }

  void step(ModelWorkspace& base, int n, const double* states, const double* actions, double* next,
            double* rewards) const override {
    step_rows_through_columns(static_cast<IbWorkspace&>(base), n, states, actions, next, rewards);
  }

  void step_columns(ModelWorkspace& base, int n, double* const* vars, const double* const* actions, double* rewards,
                    unsigned char* absorbed) const override {
    auto& ws = static_cast<IbWorkspace&>(base);
    if (inputs_ == IbInputs::kWindow) {
      step_window_columns(ws, n, vars, actions, rewards);
    } else {
      step_feature_columns(ws, n, vars, actions, rewards);
    }
    std::fill(absorbed, absorbed + n, 0);
  }

  // Window layout, tile by tile (kTile rollouts, a partial last tile padded with zeros):
  // the inputs row by row from the columns (the setpoint once when every lag holds the
  // same), both networks on the tile, the exact parts of the step, and the new
  // observation over the oldest lag (column_shift()).
  void step_window_columns(IbWorkspace& ws, int n, double* const* vars, const double* const* actions,
                           double* rewards) const {
    const auto n_in = static_cast<std::size_t>(ib_network_inputs(inputs_, lags_));
    constexpr int kOldest = kIbWindowSize - kIbObsCount;
    for (int i0 = 0; i0 < n; i0 += kTile) {
      const int m = std::min(kTile, n - i0);
      // The clipped action and the new steerings (network inputs 180..185).
      alignas(64) double extra[6][kTile] = {};
      bool all_held = true;
      for (int j = 0; j < m; ++j) {
        const int i = i0 + j;
        bool held = true;
        for (int lag = 1; lag < kIbHistoryLen; ++lag) held = held && vars[kIbObsCount * lag + 3][i] == vars[3][i];
        ws.setpoint_held[static_cast<std::size_t>(j)] = held;
        all_held = all_held && held;
        for (int k = 0; k < 3; ++k) extra[k][j] = std::clamp(actions[k][i], -1.0, 1.0);
        extra[3][j] = plants::ib_next_velocity(vars[0][i], extra[0][j]);
        extra[4][j] = plants::ib_next_gain(vars[1][i], extra[1][j]);
        extra[5][j] = plants::ib_next_shift(vars[2][i], extra[2][j]);
      }
      for (int j = m; j < kTile; ++j) ws.setpoint_held[static_cast<std::size_t>(j)] = true;
      auto fill_row = [&](int k, float* row) {
        const double* src = k < kIbWindowSize ? vars[k] + i0 : extra[k - kIbWindowSize];
        for (int j = 0; j < m; ++j) row[j] = static_cast<float>(src[j]);
        for (int j = m; j < kTile; ++j) row[j] = 0.0F;
      };
      for (std::size_t r = 0; r < kept_.size(); ++r) fill_row(kept_[r], ws.merged.data() + r * kTile);
      merged_c_.forward_tile(ws.merged.data(), ws.scratch.data(), ws.c.data());
      merged_f_.forward_tile(ws.merged.data(), ws.scratch.data(), ws.f.data());
      if (!all_held) {
        // A rollout whose window holds more than one setpoint takes the full network.
        for (std::size_t k = 0; k < n_in; ++k) fill_row(static_cast<int>(k), ws.in.data() + k * kTile);
        tile_c_.forward_tile(ws.in.data(), ws.scratch.data(), ws.c_full.data());
        tile_f_.forward_tile(ws.in.data(), ws.scratch.data(), ws.f_full.data());
        for (std::size_t j = 0; j < static_cast<std::size_t>(kTile); ++j) {
          if (ws.setpoint_held[j]) continue;
          ws.c[j] = ws.c_full[j];
          ws.f[j] = ws.f_full[j];
        }
      }
      for (int j = 0; j < m; ++j) {
        const int i = i0 + j;
        // Consumption and fatigue are non-negative in the benchmark; a network may
        // undershoot slightly near zero.
        const double c = std::max(0.0, static_cast<double>(ws.c[static_cast<std::size_t>(j)]));
        const double f = std::max(0.0, static_cast<double>(ws.f[static_cast<std::size_t>(j)]));
        const double v = plants::ib_next_velocity(vars[0][i], actions[0][i]);
        const double g = plants::ib_next_gain(vars[1][i], actions[1][i]);
        const double h = plants::ib_next_shift(vars[2][i], actions[2][i]);
        const double p = vars[3][i];
        vars[kOldest + 0][i] = v;
        vars[kOldest + 1][i] = g;
        vars[kOldest + 2][i] = h;
        vars[kOldest + 3][i] = p;
        vars[kOldest + 4][i] = c;
        vars[kOldest + 5][i] = f;
        rewards[i] = -c - 3.0 * f;
      }
    }
  }

  // Features layout, tile by tile: the features row by row from the columns (the
  // lags' coc from their seventh value, the goldstone penalties vectorised in float:
  // network inputs need no more), both networks, the exact parts of the step in
  // double, and the new observation with its coc over the oldest lag.
  void step_feature_columns(IbWorkspace& ws, int n, double* const* vars, const double* const* actions,
                            double* rewards) const {
    constexpr int kS = kFeatureStride;
    const int oldest = kS * (kIbHistoryLen - 1);
    auto coc = [&](int lag, int i) { return vars[kS * lag + 6][i]; };
    for (int i0 = 0; i0 < n; i0 += kTile) {
      const int m = std::min(kTile, n - i0);
      alignas(64) double a[3][kTile] = {};
      alignas(64) double vn[kTile] = {};
      alignas(64) double gn[kTile] = {};
      alignas(64) double hn[kTile] = {};
      alignas(64) double he[kTile] = {};
      alignas(64) double fb_next[kTile] = {};
      alignas(64) double oc_next[kTile];
      for (int j = 0; j < kTile; ++j) oc_next[j] = 1.0;  // padding: a finite log
      for (int j = 0; j < m; ++j) {
        const int i = i0 + j;
        for (int k = 0; k < 3; ++k) a[k][j] = std::clamp(actions[k][i], -1.0, 1.0);
        vn[j] = plants::ib_next_velocity(vars[0][i], a[0][j]);
        gn[j] = plants::ib_next_gain(vars[1][i], a[1][j]);
        hn[j] = plants::ib_next_shift(vars[2][i], a[2][j]);
        he[j] = plants::ib_effective_shift(hn[j], vars[3][i]);
        // The next step's delayed operational cost: coc at lags 8..4 (features()'s oc_at(-1)).
        double sum = 0;
        for (int q = 0; q < 5; ++q) sum += kConv[static_cast<std::size_t>(q)] * coc(8 - q, i);
        oc_next[j] = sum;
        fb_next[j] = ib_basic_fatigue(vn[j], gn[j]);
      }
      auto row = [&](int r) { return ws.in.data() + static_cast<std::ptrdiff_t>(r) * kTile; };
      auto put = [&](int r, auto value) {
        float* dst = row(r);
        for (int j = 0; j < m; ++j) dst[j] = static_cast<float>(value(j));
        for (int j = m; j < kTile; ++j) dst[j] = 0.0F;
      };
      for (int k = 0; k < kIbHistoryLen; ++k) {
        for (int q = 0; q < 3; ++q) put(kFSteer + 3 * k + q, [&](int j) { return vars[kS * k + q][i0 + j]; });
      }
      put(kFP, [&](int j) { return vars[3][i0 + j]; });
      for (int k = 0; k < 3; ++k) put(kFAction + k, [&](int j) { return a[k][j]; });
      put(kFNew + 0, [&](int j) { return vn[j]; });
      put(kFNew + 1, [&](int j) { return gn[j]; });
      put(kFNew + 2, [&](int j) { return hn[j]; });
      put(kFHe, [&](int j) { return he[j]; });
      put(kFLogOc, [&](int j) { return std::log(oc_next[j]); });
      put(kFFb, [&](int j) { return fb_next[j]; });
      for (int h = 0; h < kTile; h += simd::kLanes) {
        const simd::vf x = simd::load(row(kFHe) + h);
        for (int q = 0; q < 13; ++q) simd::store(row(kFPenalty + q) + h, penalty_f(q, x));
      }
      for (int k = 0; k < lags_; ++k) {
        put(kFLags + 2 * k, [&](int j) {
          const int i = i0 + j;
          double oc_k = 0;
          for (int q = 0; q < 5; ++q) oc_k += kConv[static_cast<std::size_t>(q)] * coc(k + 9 - q, i);
          return vars[kS * k + 4][i] - oc_k;
        });
        put(kFLags + 2 * k + 1, [&](int j) {
          const int i = i0 + j;
          return vars[kS * k + 5][i] / (ib_basic_fatigue(vars[kS * k][i], vars[kS * k + 1][i]) + 1.0);
        });
      }
      tile_c_.forward_tile(ws.in.data(), ws.scratch.data(), ws.c.data());
      tile_f_.forward_tile(ws.in.data(), ws.scratch.data(), ws.f.data());
      for (int j = 0; j < m; ++j) {
        const int i = i0 + j;
        // Into the benchmark's bands (ib_model.hpp): the expected c lies in
        // oc + [0, 25 (1 + max P)], f in [fb / 3, fb].
        const double c = oc_next[j] + std::clamp(static_cast<double>(ws.c[static_cast<std::size_t>(j)]), 0.0, kResidualMax);
        const double f = std::clamp((fb_next[j] + 1.0) * static_cast<double>(ws.f[static_cast<std::size_t>(j)]),
                                    fb_next[j] / 3.0, fb_next[j]);
        const double p = vars[3][i];
        vars[oldest + 0][i] = vn[j];
        vars[oldest + 1][i] = gn[j];
        vars[oldest + 2][i] = hn[j];
        vars[oldest + 3][i] = p;
        vars[oldest + 4][i] = c;
        vars[oldest + 5][i] = f;
        vars[oldest + 6][i] = coc_of_values(vn[j], gn[j], p);
        rewards[i] = -c - 3.0 * f;
      }
    }
  }

  // The goldstone penalty P_j(x) (plants::IbModel::penalty) for 16 values in float.
  simd::vf penalty_f(int j, simd::vf x) const {
    const PenaltyF& s = penalty_[static_cast<std::size_t>(j)];
    const simd::vf ax = x < 0.0F ? -x : x;
    const simd::vf sign = x < 0.0F ? simd::splat(-1.0F) : simd::splat(1.0F);
    const simd::vf d = simd::vmax(simd::splat(1e-30F), ax - s.ao);
    const simd::vf outer = sign * (s.am + s.sc * simd::exp_f(s.ex * simd::log_f(d)));
    const simd::vf t = ax <= s.ao ? x * s.am_over_ao : outer;
    const simd::vf r2 = t * t;
    return (s.neg_an * r2 + s.bn * (r2 * r2)) + s.kn_sn * t;
  }

  // step(): the rows transposed into the workspace's columns (with the kept values
  // filled in), the column step, and the shifted window back into rows.
  void step_rows_through_columns(IbWorkspace& ws, int n, const double* states, const double* actions, double* next,
                                 double* rewards) const {
    const auto cap = static_cast<std::size_t>(ws.capacity());
    const std::size_t cs = column_state_size();
    for (std::size_t k = 0; k < cs; ++k) ws.var[k] = ws.columns.data() + k * cap;
    for (std::size_t k = 0; k < 3; ++k) ws.act[k] = ws.columns.data() + (cs + k) * cap;
    for (int i = 0; i < n; ++i) {
      for (int v = 0; v < kIbWindowSize; ++v) ws.var[column_of(static_cast<std::size_t>(v))][i] = states[kIbWindowSize * i + v];
      for (int k = 0; k < 3; ++k) ws.act[static_cast<std::size_t>(k)][i] = actions[3 * i + k];
    }
    init_columns(n, ws.var.data());
    const double* act[3] = {ws.act[0], ws.act[1], ws.act[2]};
    step_columns(ws, n, ws.var.data(), act, rewards, ws.absorbed.data());
    const std::size_t oldest = cs - column_shift();
    for (int i = 0; i < n; ++i) {
      double* o = next + kIbWindowSize * i;
      for (std::size_t k = 0; k < static_cast<std::size_t>(kIbObsCount); ++k) o[k] = ws.var[oldest + k][i];
      std::copy(states + kIbWindowSize * i, states + kIbWindowSize * i + (kIbWindowSize - kIbObsCount), o + kIbObsCount);
    }
  }

  bool in_goal(const double* /*state*/) const override { return false; }
  // What a step multiplies: the window layout with its setpoint columns merged.
  double flops_per_step() const override {
    return inputs_ == IbInputs::kWindow ? merged_c_.flops_per_sample() + merged_f_.flops_per_sample()
                                        : tile_c_.flops_per_sample() + tile_f_.flops_per_sample();
  }

  nlohmann::json networks_json() const override { return {{"c", network_to_json(c_)}, {"f", network_to_json(f_)}}; }

  // The window layout writes no options, so a re-saved old file is unchanged.
  nlohmann::json options_json() const override {
    if (inputs_ == IbInputs::kWindow) return nullptr;
    return {{"inputs", ib_inputs_name(inputs_)}, {"lags", lags_}};
  }

 private:
  void check_shape(const Network& net, const std::string& name) const {
    const int want = ib_network_inputs(inputs_, lags_);
    if (net.inputs() != want || net.outputs() != 1 || net.output != OutputKind::kLinear) {
      throw std::runtime_error("network '" + name + "' must map " + std::to_string(want) + " inputs (layout " +
                               ib_inputs_name(inputs_) + ", " + std::to_string(lags_) + " lags) to 1 linear output, has " +
                               std::to_string(net.inputs()) + " inputs");
    }
  }

  std::string plant_ = "ib";
  Network c_;
  Network f_;
  IbInputs inputs_;
  int lags_;
  TileNetwork tile_c_;
  TileNetwork tile_f_;
  // Window layout: the networks with the setpoint's lags merged, and which inputs stay.
  TileNetwork merged_c_;
  TileNetwork merged_f_;
  std::vector<int> kept_;
  std::size_t scratch_ = 0;
  // Features layout: the goldstone penalties' shapes in float (penalty_f).
  struct PenaltyF {
    float ao, am, ex, sc, am_over_ao, neg_an, bn, kn_sn;
  };
  std::array<PenaltyF, 13> penalty_{};

  // Column values per lag: the observation, and in the features layout its coc.
  int per_lag() const { return inputs_ == IbInputs::kWindow ? kIbObsCount : kFeatureStride; }
  // coc_of() of one observation (the same expression, so the same double).
  static double coc_of_values(double v, double g, double p) {
    return std::exp((((2.0 * p) + (2.5 * g)) + (4.0 * v)) / 100.0);
  }
};

// ---------------------------------------------------------------------------
// Training
// ---------------------------------------------------------------------------

// Rows to fit: network inputs (one column per row) and the two targets.
struct Rows {
  MatrixF x;
  MatrixF yc;
  MatrixF yf;
};

// Targets of the layout from the recorded next c, f and the derived oc, fb.
void targets(IbInputs inputs, const Derived& d, double next_c, double next_f, float& yc, float& yf) {
  if (inputs == IbInputs::kWindow) {
    yc = static_cast<float>(next_c);
    yf = static_cast<float>(next_f);
  } else {
    yc = static_cast<float>(next_c - d.oc_next);
    yf = static_cast<float>(next_f / (d.fb_next + 1.0));
  }
}

Derived inputs_of(IbInputs inputs, int lags, const double* window, const double* action, float* out) {
  if (inputs == IbInputs::kWindow) {
    window_inputs(window, action, out);
    Derived d;
    return d;
  }
  return features(lags, window, action, out);
}

Rows rows_of(const plants::Dataset& d, const std::vector<std::size_t>& rows, const std::vector<std::size_t>& traj_begin,
             IbInputs inputs, int lags) {
  const std::array<int, 3> act{column(d, kActions[0]), column(d, kActions[1]), column(d, kActions[2])};
  const int nc = column(d, "next_c");
  const int nf = column(d, "next_f");
  Rows out;
  const auto n = static_cast<Eigen::Index>(rows.size());
  out.x.resize(ib_network_inputs(inputs, lags), n);
  out.yc.resize(1, n);
  out.yf.resize(1, n);
  std::array<double, kIbWindowSize> window{};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t r = rows[i];
    const auto col = static_cast<Eigen::Index>(i);
    ib_window(d, r, traj_begin[r], window.data());
    const std::array<double, 3> a{d.at(r, act[0]), d.at(r, act[1]), d.at(r, act[2])};
    const Derived der = inputs_of(inputs, lags, window.data(), a.data(), out.x.col(col).data());
    targets(inputs, der, d.at(r, nc), d.at(r, nf), out.yc(0, col), out.yf(0, col));
  }
  return out;
}

// Rollout augmentation: the model rolled `horizon` steps under the recorded actions
// from starts every `stride` rows of the given rows' trajectories; each visited
// window (v, g, h, p exact, c and f the model's own) becomes a row with the recorded
// targets, so the networks learn to work from their own predictions.
Rows rollout_rows(const WorldModel& model, const plants::Dataset& d, const std::vector<std::size_t>& rows,
                  const std::vector<std::size_t>& traj_begin, IbInputs inputs, int lags, int horizon, int stride) {
  const std::array<int, 3> act{column(d, kActions[0]), column(d, kActions[1]), column(d, kActions[2])};
  const int nc = column(d, "next_c");
  const int nf = column(d, "next_f");
  const int traj = column(d, "traj");
  // Starts: rows whose next `horizon` rows lie in the same trajectory and in `rows`.
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t r = rows[i];
    if (r < traj_begin[r] + kIbHistoryLen - 1 || (r - traj_begin[r]) % static_cast<std::size_t>(stride) != 0) continue;
    const std::size_t last = r + static_cast<std::size_t>(horizon);
    if (last >= d.rows || i + static_cast<std::size_t>(horizon) >= rows.size() || rows[i + static_cast<std::size_t>(horizon)] != last ||
        d.at(last, traj) != d.at(r, traj)) {
      continue;
    }
    starts.push_back(r);
  }
  const int n = static_cast<int>(starts.size());
  Rows out;
  const auto total = static_cast<Eigen::Index>(n) * (horizon - 1);
  out.x.resize(ib_network_inputs(inputs, lags), total);
  out.yc.resize(1, total);
  out.yf.resize(1, total);
  if (n == 0) return out;
  std::vector<double> s(static_cast<std::size_t>(n) * kIbWindowSize), nx(s.size()), a(static_cast<std::size_t>(n) * 3),
      rw(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) ib_window(d, starts[static_cast<std::size_t>(i)], traj_begin[starts[static_cast<std::size_t>(i)]], &s[static_cast<std::size_t>(i) * kIbWindowSize]);
  auto ws = model.make_workspace(n);
  Eigen::Index col = 0;
  for (int k = 0; k < horizon; ++k) {
    for (int i = 0; i < n; ++i) {
      const std::size_t r = starts[static_cast<std::size_t>(i)] + static_cast<std::size_t>(k);
      for (std::size_t j = 0; j < 3; ++j) a[static_cast<std::size_t>(i) * 3 + j] = d.at(r, act[j]);
      if (k > 0) {
        const double* w = &s[static_cast<std::size_t>(i) * kIbWindowSize];
        const Derived der = inputs_of(inputs, lags, w, &a[static_cast<std::size_t>(i) * 3], out.x.col(col).data());
        targets(inputs, der, d.at(r, nc), d.at(r, nf), out.yc(0, col), out.yf(0, col));
        ++col;
      }
    }
    model.step(*ws, n, s.data(), a.data(), nx.data(), rw.data());
    std::swap(s, nx);
  }
  return out;
}

Rows concat(const Rows& a, const Rows& b) {
  Rows out;
  out.x.resize(a.x.rows(), a.x.cols() + b.x.cols());
  out.x << a.x, b.x;
  out.yc.resize(1, a.yc.cols() + b.yc.cols());
  out.yc << a.yc, b.yc;
  out.yf.resize(1, a.yf.cols() + b.yf.cols());
  out.yf << a.yf, b.yf;
  return out;
}

nlohmann::json report_json(const TrainReport& r, Eigen::Index train_rows, Eigen::Index val_rows) {
  return {{"epochs", r.epochs}, {"best_epoch", r.best_epoch}, {"train_rmse", r.train_rmse},
          {"validation_rmse", r.validation_rmse}, {"train_rows", train_rows}, {"validation_rows", val_rows}};
}

}  // namespace

const char* ib_inputs_name(IbInputs inputs) { return inputs == IbInputs::kWindow ? "window" : "features"; }

IbInputs ib_inputs_from_name(const std::string& name) {
  if (name == "window") return IbInputs::kWindow;
  if (name == "features") return IbInputs::kFeatures;
  throw std::runtime_error("unknown IB model inputs '" + name + "' (known: features, window)");
}

int ib_network_inputs(IbInputs inputs, int lags) { return inputs == IbInputs::kWindow ? kWindowInputs : kFLags + 2 * lags; }

double ib_operational_cost(const double* window, int lag) {
  double s = 0;
  for (int i = 0; i < 5; ++i) s += kConv[static_cast<std::size_t>(i)] * coc_of(window, lag + 9 - i);
  return s;
}

double ib_basic_fatigue(double v, double g) { return std::max(0.0, (30000.0 / ((5.0 * v) + 100.0)) - (0.01 * (g * g))); }

void ib_features(IbInputs inputs, int lags, const double* window, const double* action, float* out) {
  inputs_of(inputs, lags, window, action, out);
}

std::unique_ptr<WorldModel> make_ib_model(Network c, Network f, IbInputs inputs, int lags) {
  return std::make_unique<IbWorldModel>(std::move(c), std::move(f), inputs, lags);
}

IbTrained train_ib_model(const plants::Dataset& data, const std::vector<std::size_t>& train_rows,
                         const std::vector<std::size_t>& val_rows, const std::vector<std::size_t>& row_traj_begin,
                         const ModelTrainConfig& config, const std::function<void(const std::string&)>& progress) {
  const IbInputs inputs = ib_inputs_from_name(config.ib_inputs);
  const int lags = inputs == IbInputs::kWindow ? 0 : config.ib_lags;
  if (lags < 0 || lags > kIbMaxFeedbackLags) {
    throw std::runtime_error("ib_lags: " + std::to_string(lags) + " is not in [0, " + std::to_string(kIbMaxFeedbackLags) + "]");
  }
  if (config.ib_rollout_rounds < 0) throw std::runtime_error("ib_rollout_rounds: must be >= 0");
  const int threads = config.threads > 0 ? config.threads : std::max(1U, std::thread::hardware_concurrency());
  const Rows base_train = rows_of(data, train_rows, row_traj_begin, inputs, lags);
  const Rows base_val = rows_of(data, val_rows, row_traj_begin, inputs, lags);

  Rows tr = base_train;
  const Rows& va = base_val;
  IbTrained out;
  std::array<Network, 2> nets;
  std::array<TrainReport, 2> reports;
  std::array<Eigen::Index, 2> rows_used{};
  for (int round = 0; round <= config.ib_rollout_rounds; ++round) {
    const std::string tag = round == 0 ? "" : " (rollout round " + std::to_string(round) + ")";
    std::exception_ptr error;
    auto fit = [&](int k) {
      const char* name = k == 0 ? "c" : "f";
      TrainConfig tc = config.net;
      // Network k of rollout round `round` (k < 2).
      tc.seed = child_seed(config.seed, SeedStream::kIbNetwork, 2 * static_cast<std::uint64_t>(round) + static_cast<std::uint64_t>(k));
      nets[static_cast<std::size_t>(k)] = train_network(
          tr.x, k == 0 ? tr.yc : tr.yf, va.x, k == 0 ? va.yc : va.yf, OutputKind::kLinear, tc, &reports[static_cast<std::size_t>(k)],
          [&](int epoch, double val) {
            if (progress && epoch % 25 == 0) {
              progress(std::string(name) + tag + ": epoch " + std::to_string(epoch) + " held-out rmse " + std::to_string(val));
            }
          });
    };
    // Rollout rounds refit f only: with the exact oc the c network's open-loop error
    // is already close to its one-step error, and refitting it on rollout rows made
    // it slightly worse (docs/notes/ib_model.md).
    if (round > 0) {
      fit(1);
    } else if (threads >= 2) {
      std::thread worker([&] {
        try {
          fit(1);
        } catch (...) {
          error = std::current_exception();
        }
      });
      try {
        fit(0);
      } catch (...) {
        worker.join();
        throw;
      }
      worker.join();
      if (error) std::rethrow_exception(error);
    } else {
      fit(0);
      fit(1);
    }
    rows_used[1] = tr.x.cols();
    if (round == 0) rows_used[0] = tr.x.cols();
    if (progress) {
      for (int k = round == 0 ? 0 : 1; k < 2; ++k) {
        const TrainReport& r = reports[static_cast<std::size_t>(k)];
        progress(std::string(k == 0 ? "c" : "f") + tag + ": done after " + std::to_string(r.epochs) + " epochs (best " +
                 std::to_string(r.best_epoch) + "), held-out rmse " + std::to_string(r.validation_rmse));
      }
    }
    out.model = make_ib_model(nets[0], nets[1], inputs, lags);
    out.networks = {{"c", report_json(reports[0], rows_used[0], va.x.cols())},
                    {"f", report_json(reports[1], rows_used[1], va.x.cols())}};
    if (round == config.ib_rollout_rounds) break;
    // Next round: the base rows plus this model's own rollouts along the training
    // trajectories. Early stopping stays on the recorded held-out rows: rollout rows
    // of the held-out trajectories come from a model that never saw them, those of
    // the training trajectories from one that did, so their errors are not
    // comparable and stopped the f network after a few epochs when mixed in.
    constexpr int kHorizon = 50;
    constexpr int kStride = 50;
    tr = concat(base_train, rollout_rows(*out.model, data, train_rows, row_traj_begin, inputs, lags, kHorizon, kStride));
  }
  out.networks["inputs"] = ib_inputs_name(inputs);
  out.networks["lags"] = lags;
  out.networks["rollout_rounds"] = config.ib_rollout_rounds;
  return out;
}

std::unique_ptr<WorldModel> parse_ib_model(const nlohmann::json& j, const std::string& where) {
  IbInputs inputs = IbInputs::kWindow;  // files written before "options" existed
  int lags = 0;
  if (j.contains("options")) {
    const nlohmann::json& o = j["options"];
    if (!o.is_object()) throw std::runtime_error(where + ": options: not an object");
    if (o.contains("inputs")) {
      if (!o["inputs"].is_string()) throw std::runtime_error(where + ": options.inputs: not a string");
      try {
        inputs = ib_inputs_from_name(o["inputs"].get<std::string>());
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(where + ": options.inputs: " + e.what());
      }
    }
    if (inputs == IbInputs::kFeatures) {
      if (!o.contains("lags") || !o["lags"].is_number_integer()) {
        throw std::runtime_error(where + ": options.lags: missing or not an integer");
      }
      lags = o["lags"].get<int>();
      if (lags < 0 || lags > kIbMaxFeedbackLags) {
        throw std::runtime_error(where + ": options.lags: " + std::to_string(lags) + " is not in [0, " +
                                 std::to_string(kIbMaxFeedbackLags) + "]");
      }
    }
  }
  const nlohmann::json& nets = j["networks"];
  auto net = [&](const char* name) {
    if (!nets.contains(name)) throw std::runtime_error(where + ": networks." + name + ": missing");
    return network_from_json(nets[name], where + ": networks." + name);
  };
  try {
    return make_ib_model(net("c"), net("f"), inputs, lags);
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    if (msg.rfind(where, 0) == 0) throw;
    throw std::runtime_error(where + ": " + msg);
  }
}

}  // namespace fuzzyrl::trainer
