// TileNetwork: register-tiled layer kernel with bias and activation fused.
#include "trainer/model/tile_mlp.hpp"

#include <algorithm>
#include <stdexcept>

namespace fuzzyrl::trainer {
namespace {

using simd::vf;
constexpr int kTile = TileNetwork::kTile;

enum class Activation { kTanh, kLinear, kLogistic };

template <Activation A>
inline vf activate(vf x) {
  if constexpr (A == Activation::kTanh) return simd::tanh_f(x);
  if constexpr (A == Activation::kLogistic) return simd::logistic_f(x);
  return x;
}

// Rows [r0, r0 + R) of one layer over one tile: R x 2 accumulators (R <= 8 keeps
// them and the two input vectors in AVX-512's 32 registers), each starting at the
// bias and adding weight x input in input order (for R <= 4 the even and the odd
// inputs in two sums, added last), activated in registers.
template <int R, Activation A>
inline void layer_rows(const float* weight_t, const float* bias, int rows, int cols, int r0, const float* in,
                       float* out) {
  vf acc[R][2];
  for (int r = 0; r < R; ++r) acc[r][0] = acc[r][1] = simd::splat(bias[r0 + r]);
  int k = 0;
  if constexpr (R <= 4) {
    // Few rows (the output layer): a second set of accumulators for the odd inputs,
    // added at the end, keeps enough multiply-adds in flight to hide their latency.
    vf odd[R][2];
    for (int r = 0; r < R; ++r) odd[r][0] = odd[r][1] = simd::splat(0.0F);
    for (; k + 2 <= cols; k += 2) {
      const vf x0 = simd::load(in + k * kTile);
      const vf x1 = simd::load(in + k * kTile + simd::kLanes);
      const vf y0 = simd::load(in + (k + 1) * kTile);
      const vf y1 = simd::load(in + (k + 1) * kTile + simd::kLanes);
      const float* w = weight_t + static_cast<std::ptrdiff_t>(k) * rows + r0;
      const float* wn = w + rows;
      for (int r = 0; r < R; ++r) {
        acc[r][0] += w[r] * x0;
        acc[r][1] += w[r] * x1;
        odd[r][0] += wn[r] * y0;
        odd[r][1] += wn[r] * y1;
      }
    }
    for (int r = 0; r < R; ++r) {
      acc[r][0] += odd[r][0];
      acc[r][1] += odd[r][1];
    }
  }
  for (; k < cols; ++k) {
    const vf x0 = simd::load(in + k * kTile);
    const vf x1 = simd::load(in + k * kTile + simd::kLanes);
    const float* w = weight_t + static_cast<std::ptrdiff_t>(k) * rows + r0;
    for (int r = 0; r < R; ++r) {
      acc[r][0] += w[r] * x0;
      acc[r][1] += w[r] * x1;
    }
  }
  for (int r = 0; r < R; ++r) {
    simd::store(out + (r0 + r) * kTile, activate<A>(acc[r][0]));
    simd::store(out + (r0 + r) * kTile + simd::kLanes, activate<A>(acc[r][1]));
  }
}

template <Activation A>
void layer(const float* weight_t, const float* bias, int rows, int cols, const float* in, float* out) {
  int r = 0;
  for (; r + 8 <= rows; r += 8) layer_rows<8, A>(weight_t, bias, rows, cols, r, in, out);
  if (r + 4 <= rows) {
    layer_rows<4, A>(weight_t, bias, rows, cols, r, in, out);
    r += 4;
  }
  if (r + 2 <= rows) {
    layer_rows<2, A>(weight_t, bias, rows, cols, r, in, out);
    r += 2;
  }
  if (r < rows) layer_rows<1, A>(weight_t, bias, rows, cols, r, in, out);
}

void layer(const float* weight_t, const float* bias, int rows, int cols, const float* in, float* out, Activation act) {
  switch (act) {
    case Activation::kTanh: layer<Activation::kTanh>(weight_t, bias, rows, cols, in, out); return;
    case Activation::kLogistic: layer<Activation::kLogistic>(weight_t, bias, rows, cols, in, out); return;
    case Activation::kLinear: layer<Activation::kLinear>(weight_t, bias, rows, cols, in, out); return;
  }
}

}  // namespace

TileNetwork::TileNetwork(const FusedNetwork& net) : TileNetwork(net.layers(), net.output(), net.flops_per_sample()) {}

TileNetwork::TileNetwork(const std::vector<Layer>& layers, OutputKind output, double flops)
    : output_(output), flops_(flops) {
  if (layers.empty()) throw std::invalid_argument("network has no layers");
  inputs_ = static_cast<int>(layers.front().weight.cols());
  outputs_ = static_cast<int>(layers.back().weight.rows());
  for (const Layer& l : layers) {
    PackedLayer p;
    p.rows = static_cast<int>(l.weight.rows());
    p.cols = static_cast<int>(l.weight.cols());
    p.weight_t.resize(static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.cols));
    for (int k = 0; k < p.cols; ++k) {
      for (int r = 0; r < p.rows; ++r) p.weight_t[static_cast<std::size_t>(k * p.rows + r)] = l.weight(r, k);
    }
    p.bias.assign(l.bias.data(), l.bias.data() + l.bias.size());
    max_width_ = std::max(max_width_, p.rows);
    layers_.push_back(std::move(p));
  }
}

void TileNetwork::forward_tile(const float* in, float* scratch, float* out) const {
  float* a = scratch;
  float* b = scratch + static_cast<std::ptrdiff_t>(max_width_) * kTile;
  const float* cur = in;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const PackedLayer& p = layers_[l];
    const bool last = l + 1 == layers_.size();
    const Activation act = !last ? Activation::kTanh
                                 : (output_ == OutputKind::kLogistic ? Activation::kLogistic : Activation::kLinear);
    float* dst = last ? out : (cur == a ? b : a);
    layer(p.weight_t.data(), p.bias.data(), p.rows, p.cols, cur, dst, act);
    cur = dst;
  }
}

}  // namespace fuzzyrl::trainer
