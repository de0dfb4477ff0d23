#pragma once
// TileNetwork: a FusedNetwork's layers repacked for the rollout kernels, evaluated on
// tiles of kTile columns (one column = one rollout) with every layer's bias and
// activation applied in registers before the tile is stored.
//
// Why not Eigen's GEMM here: the rollouts' products are thin (6 or 32 inputs, 32
// outputs) and the fitness engine needs each column's result to depend on that
// column alone, whatever else is in the batch (a search must be reproducible for any
// thread count and batch composition). A tile kernel that runs the same instruction
// sequence for every lane gives both: the inner loop is one broadcast weight times a
// column vector per multiply-add, the accumulation order is fixed by the layer's shape,
// and a partly filled tile is padded, never computed by another code path.
//
// Layout: activations of a tile are rows of kTile floats (row r of a layer at
// r * kTile), so a layer reads kTile-wide rows and writes kTile-wide rows.
//
// Thread contract: immutable after construction, shared by any number of threads;
// forward_tile() is real-time safe (no allocation, no exceptions; the caller owns the
// scratch, scratch_floats() floats).
#include <cstddef>
#include <vector>

#include "trainer/model/mlp.hpp"
#include "trainer/model/simd.hpp"

namespace fuzzyrl::trainer {

class TileNetwork {
 public:
  static constexpr int kTile = 2 * simd::kLanes;

  TileNetwork() = default;
  explicit TileNetwork(const FusedNetwork& net);
  // From inference layers directly (e.g. a first layer whose columns of inputs that are
  // always equal were summed into one); `flops` is what one column is counted as.
  TileNetwork(const std::vector<Layer>& layers, OutputKind output, double flops);

  int inputs() const { return inputs_; }
  int outputs() const { return outputs_; }
  // Floats of scratch forward_tile() needs (two activation tiles of the widest layer).
  std::size_t scratch_floats() const { return 2 * static_cast<std::size_t>(max_width_) * kTile; }
  double flops_per_sample() const { return flops_; }

  // in: inputs() rows of kTile floats; out: outputs() rows of kTile floats (may not
  // alias `in` or the scratch). Hidden layers tanh, the last layer linear or logistic.
  void forward_tile(const float* in, float* scratch, float* out) const;

 private:
  struct PackedLayer {
    int rows = 0;                 // outputs
    int cols = 0;                 // inputs
    std::vector<float> weight_t;  // cols x rows: weight (r, k) at k * rows + r
    std::vector<float> bias;
  };
  std::vector<PackedLayer> layers_;
  OutputKind output_ = OutputKind::kLinear;
  int inputs_ = 0;
  int outputs_ = 0;
  int max_width_ = 0;
  double flops_ = 0;
};

}  // namespace fuzzyrl::trainer
