#pragma once
// Feed-forward networks on Eigen, in single precision.
//
// Why float: the world models are fitted to noisy plant data (one-step errors of
// ~1e-3 relative at best), far above float's 6e-8 resolution, while float GEMM runs
// about twice as fast as double on this machine (PLATFORM_NOTES.md "Eigen": 114 vs 53
// GFLOP/s at 64x64 with AVX-512). The rollout state itself is kept in double by the
// callers; only the network arithmetic is float.
//
// A Network is the const model: layer weights plus the input/output normalisation
// learned from the data. Hidden layers use tanh; the output is linear (regression)
// or logistic (a probability). FusedNetwork is its inference form with the
// normalisation folded into the first and last layers, so a rollout feeds raw
// values; MlpWorkspace holds its activations, sized once.
//
// Thread contract: Network and FusedNetwork are immutable after construction and may
// be shared by any number of threads. A workspace belongs to one thread.
// FusedNetwork::forward() does not allocate (for n <= the workspace's capacity; the
// small GEMM blocks Eigen needs live on the stack) and is safe to call in hot loops.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json_fwd.hpp>

namespace fuzzyrl::trainer {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using VectorF = Eigen::Matrix<float, Eigen::Dynamic, 1>;

enum class OutputKind { kLinear, kLogistic };

struct Layer {
  MatrixF weight;  // outputs x inputs
  VectorF bias;    // outputs
};

struct Network {
  // Normalised input: (x - in_mean) / in_scale, per input.
  VectorF in_mean;
  VectorF in_scale;
  // Linear outputs are de-normalised: y = y_n * out_scale + out_mean. Logistic
  // outputs are probabilities and ignore these (kept at 0 / 1).
  VectorF out_mean;
  VectorF out_scale;
  std::vector<Layer> layers;  // tanh on every layer but the last
  OutputKind output = OutputKind::kLinear;

  int inputs() const { return static_cast<int>(in_mean.size()); }
  int outputs() const { return static_cast<int>(out_mean.size()); }
  std::size_t parameter_count() const;
};

// Glorot-uniform weights, zero biases, identity normalisation. `hidden` gives the
// width of each hidden layer.
Network make_network(int inputs, const std::vector<int>& hidden, int outputs, OutputKind output,
                     std::uint64_t seed);

// Column-batched evaluation of raw inputs (inputs x n) into raw outputs (outputs x n).
// Allocating; for tests and tools. The hot path is FusedNetwork.
MatrixF predict(const Network& net, const MatrixF& inputs);

class MlpWorkspace;

class FusedNetwork {
 public:
  FusedNetwork() = default;
  explicit FusedNetwork(const Network& net);

  int inputs() const { return inputs_; }
  int outputs() const { return outputs_; }
  int max_width() const { return max_width_; }
  OutputKind output() const { return output_; }
  // The layers with the normalisation folded in (what forward() multiplies by).
  const std::vector<Layer>& layers() const { return layers_; }
  // Floating-point operations of one forward pass of one column (2 per multiply-add,
  // plus bias adds), for the benchmarks' FLOP rate.
  double flops_per_sample() const;

  // in: inputs x n block (raw values); out: outputs x n. n <= ws capacity.
  // Real-time safe: no allocation.
  void forward(const Eigen::Ref<const MatrixF>& in, MlpWorkspace& ws, Eigen::Ref<MatrixF> out) const;

 private:
  std::vector<Layer> layers_;
  OutputKind output_ = OutputKind::kLinear;
  int inputs_ = 0;
  int outputs_ = 0;
  int max_width_ = 0;
};

// Two ping-pong activation buffers, max_width x capacity each.
class MlpWorkspace {
 public:
  MlpWorkspace() = default;
  MlpWorkspace(int max_width, int capacity) : a_(max_width, capacity), b_(max_width, capacity) {}
  int capacity() const { return static_cast<int>(a_.cols()); }

 private:
  friend class FusedNetwork;
  MatrixF a_;
  MatrixF b_;
};

// ---------------------------------------------------------------------------
// Training.
// ---------------------------------------------------------------------------
struct TrainConfig {
  std::vector<int> hidden = {64, 64};
  int max_epochs = 300;
  int batch_size = 64;
  float learning_rate = 2e-3F;   // Adam step size, decayed to 10% over max_epochs
  float weight_decay = 0.0F;     // L2 on weights (not biases)
  int patience = 30;             // epochs without held-out improvement before stopping
  std::uint64_t seed = 1;
};

struct TrainReport {
  int epochs = 0;              // epochs run
  int best_epoch = 0;          // epoch whose parameters were kept
  double train_rmse = 0;       // in output units, on the training rows
  double validation_rmse = 0;  // in output units, on the held-out rows
};

// Rows are columns: x is inputs x N, y is outputs x N (logistic: targets in [0,1]).
// Fits normalisation on the training columns, trains with Adam on shuffled
// minibatches, keeps the parameters of the best held-out epoch (early stopping).
// `progress(epoch, validation_rmse)` is called after every epoch if set.
// Throws std::invalid_argument on empty/mismatched data or non-finite values.
Network train_network(const MatrixF& x_train, const MatrixF& y_train, const MatrixF& x_val,
                      const MatrixF& y_val, OutputKind output, const TrainConfig& config,
                      TrainReport* report = nullptr,
                      const std::function<void(int, double)>& progress = {});

// Root mean square error per output row of predict(net, x) against y.
VectorF rmse(const Network& net, const MatrixF& x, const MatrixF& y);

// ---------------------------------------------------------------------------
// JSON (part of the world-model file). Floats are written as the shortest decimal
// that reads back to the same double, and every float is exactly a double, so a
// network read back is bit-identical.
// ---------------------------------------------------------------------------
nlohmann::json network_to_json(const Network& net);
// Throws std::runtime_error naming `where` and the field that is missing or wrong.
Network network_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace fuzzyrl::trainer
