// Feed-forward networks: construction, fused inference, Adam training, JSON.
#include "trainer/model/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace fuzzyrl::trainer {
namespace {

// Applies the hidden non-linearity in place.
template <typename Block>
void apply_tanh(Block&& z) {
  z = z.array().tanh();
}

template <typename Block>
void apply_output(Block&& z, OutputKind kind) {
  if (kind == OutputKind::kLogistic) z = (1.0F + (-z.array()).exp()).inverse();
}

bool all_finite(const MatrixF& m) { return m.allFinite(); }

// Per-row mean and scale (standard deviation, 1 where the row is constant so a
// constant input or output passes through unchanged).
void fit_normalisation(const MatrixF& x, VectorF& mean, VectorF& scale) {
  const auto n = static_cast<double>(x.cols());
  mean.resize(x.rows());
  scale.resize(x.rows());
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    double sum = 0.0;
    double sum2 = 0.0;
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      const double v = static_cast<double>(x(r, c));
      sum += v;
      sum2 += v * v;
    }
    const double m = sum / n;
    const double var = std::max(0.0, sum2 / n - m * m);
    const double sd = std::sqrt(var);
    mean(r) = static_cast<float>(m);
    scale(r) = sd > 1e-6 * std::max(1.0, std::abs(m)) ? static_cast<float>(sd) : 1.0F;
  }
}

MatrixF normalise(const MatrixF& x, const VectorF& mean, const VectorF& scale) {
  return (x.colwise() - mean).array().colwise() / scale.array();
}

// Forward pass in normalised space keeping every activation (for backprop).
void forward_train(const std::vector<Layer>& layers, OutputKind kind, const MatrixF& x,
                   std::vector<MatrixF>& acts) {
  acts.resize(layers.size() + 1);
  acts[0] = x;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    acts[l + 1].noalias() = layers[l].weight * acts[l];
    acts[l + 1].colwise() += layers[l].bias;
    if (l + 1 < layers.size()) {
      apply_tanh(acts[l + 1]);
    } else {
      apply_output(acts[l + 1], kind);
    }
  }
}

struct Moments {
  std::vector<MatrixF> mw, vw;
  std::vector<VectorF> mb, vb;
};

Moments zero_moments(const std::vector<Layer>& layers) {
  Moments m;
  for (const Layer& layer : layers) {
    m.mw.push_back(MatrixF::Zero(layer.weight.rows(), layer.weight.cols()));
    m.vw.push_back(MatrixF::Zero(layer.weight.rows(), layer.weight.cols()));
    m.mb.push_back(VectorF::Zero(layer.bias.size()));
    m.vb.push_back(VectorF::Zero(layer.bias.size()));
  }
  return m;
}

// One Adam update of one parameter array from its gradient.
template <typename P, typename G, typename M>
void adam_update(P& param, const G& grad, M& m, M& v, float lr, float bc1, float bc2) {
  constexpr float kBeta1 = 0.9F;
  constexpr float kBeta2 = 0.999F;
  constexpr float kEps = 1e-8F;
  m = kBeta1 * m + (1.0F - kBeta1) * grad;
  v = kBeta2 * v + (1.0F - kBeta2) * grad.cwiseProduct(grad);
  param.array() -= lr * (m.array() / bc1) / ((v.array() / bc2).sqrt() + kEps);
}

// Backprop of one minibatch and one Adam step. The output delta is (y_hat - y)/B
// for both MSE on a linear output and cross-entropy on a logistic one.
void train_step(std::vector<Layer>& layers, OutputKind kind, const MatrixF& xb, const MatrixF& yb,
                std::vector<MatrixF>& acts, Moments& mom, float lr, float weight_decay, int t) {
  forward_train(layers, kind, xb, acts);
  const float inv_b = 1.0F / static_cast<float>(xb.cols());
  MatrixF delta = (acts.back() - yb) * inv_b;
  const float bc1 = 1.0F - std::pow(0.9F, static_cast<float>(t));
  const float bc2 = 1.0F - std::pow(0.999F, static_cast<float>(t));
  for (std::size_t li = layers.size(); li-- > 0;) {
    Layer& layer = layers[li];
    MatrixF grad_w = delta * acts[li].transpose();
    if (weight_decay > 0.0F) grad_w += weight_decay * layer.weight;
    const VectorF grad_b = delta.rowwise().sum();
    if (li > 0) {
      // Gradient through tanh: (1 - a^2), computed before this layer's weights move.
      MatrixF back = layer.weight.transpose() * delta;
      delta = back.array() * (1.0F - acts[li].array().square());
    }
    adam_update(layer.weight, grad_w, mom.mw[li], mom.vw[li], lr, bc1, bc2);
    adam_update(layer.bias, grad_b, mom.mb[li], mom.vb[li], lr, bc1, bc2);
  }
}

// RMSE per output of normalised-space predictions, converted to output units.
VectorF rmse_normalised(const std::vector<Layer>& layers, OutputKind kind, const MatrixF& xn,
                        const MatrixF& yn, const VectorF& out_scale) {
  std::vector<MatrixF> acts;
  forward_train(layers, kind, xn, acts);
  const MatrixF err = acts.back() - yn;
  VectorF out(err.rows());
  for (Eigen::Index r = 0; r < err.rows(); ++r) {
    const double mse = err.row(r).cast<double>().squaredNorm() / static_cast<double>(std::max<Eigen::Index>(1, err.cols()));
    out(r) = static_cast<float>(std::sqrt(mse)) * out_scale(r);
  }
  return out;
}

double mean_of(const VectorF& v) { return v.size() == 0 ? 0.0 : static_cast<double>(v.mean()); }

void check_data(const MatrixF& x, const MatrixF& y, const char* what) {
  if (x.cols() != y.cols()) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(x.cols()) + " input columns but " +
                                std::to_string(y.cols()) + " target columns");
  }
  if (!all_finite(x) || !all_finite(y)) throw std::invalid_argument(std::string(what) + ": non-finite value");
}

}  // namespace

std::size_t Network::parameter_count() const {
  std::size_t n = 0;
  for (const Layer& layer : layers) n += static_cast<std::size_t>(layer.weight.size() + layer.bias.size());
  return n;
}

Network make_network(int inputs, const std::vector<int>& hidden, int outputs, OutputKind output,
                     std::uint64_t seed) {
  if (inputs <= 0 || outputs <= 0) throw std::invalid_argument("network needs at least one input and one output");
  std::mt19937_64 rng(seed);
  Network net;
  net.in_mean = VectorF::Zero(inputs);
  net.in_scale = VectorF::Ones(inputs);
  net.out_mean = VectorF::Zero(outputs);
  net.out_scale = VectorF::Ones(outputs);
  net.output = output;
  int prev = inputs;
  std::vector<int> widths = hidden;
  widths.push_back(outputs);
  for (int width : widths) {
    if (width <= 0) throw std::invalid_argument("hidden layer width must be positive, got " + std::to_string(width));
    const double limit = std::sqrt(6.0 / static_cast<double>(prev + width));
    std::uniform_real_distribution<double> u(-limit, limit);
    Layer layer;
    layer.weight.resize(width, prev);
    for (Eigen::Index i = 0; i < layer.weight.size(); ++i) layer.weight.data()[i] = static_cast<float>(u(rng));
    layer.bias = VectorF::Zero(width);
    net.layers.push_back(std::move(layer));
    prev = width;
  }
  return net;
}

MatrixF predict(const Network& net, const MatrixF& inputs) {
  std::vector<MatrixF> acts;
  forward_train(net.layers, net.output, normalise(inputs, net.in_mean, net.in_scale), acts);
  MatrixF y = acts.back();
  if (net.output == OutputKind::kLinear) {
    y = (y.array().colwise() * net.out_scale.array()).colwise() + net.out_mean.array();
  }
  return y;
}

FusedNetwork::FusedNetwork(const Network& net)
    : layers_(net.layers), output_(net.output), inputs_(net.inputs()), outputs_(net.outputs()) {
  if (layers_.empty()) throw std::invalid_argument("network has no layers");
  // x_n = (x - mean) / scale folded into layer 0: W' = W diag(1/scale), b' = b - W' mean.
  Layer& first = layers_.front();
  first.weight = first.weight.array().rowwise() / net.in_scale.transpose().array();
  first.bias -= first.weight * net.in_mean;
  // y = y_n * scale + mean folded into the last layer (linear outputs only).
  if (output_ == OutputKind::kLinear) {
    Layer& last = layers_.back();
    last.weight = last.weight.array().colwise() * net.out_scale.array();
    last.bias = last.bias.cwiseProduct(net.out_scale) + net.out_mean;
  }
  for (const Layer& layer : layers_) max_width_ = std::max(max_width_, static_cast<int>(layer.weight.rows()));
}

double FusedNetwork::flops_per_sample() const {
  double f = 0.0;
  for (const Layer& layer : layers_) f += 2.0 * static_cast<double>(layer.weight.size()) + static_cast<double>(layer.bias.size());
  return f;
}

void FusedNetwork::forward(const Eigen::Ref<const MatrixF>& in, MlpWorkspace& ws, Eigen::Ref<MatrixF> out) const {
  const Eigen::Index n = in.cols();
  if (layers_.size() == 1) {
    out.noalias() = layers_[0].weight * in;
    out.colwise() += layers_[0].bias;
    apply_output(out, output_);
    return;
  }
  MatrixF* cur = &ws.a_;
  MatrixF* other = &ws.b_;
  {
    auto h = cur->topLeftCorner(layers_[0].weight.rows(), n);
    h.noalias() = layers_[0].weight * in;
    h.colwise() += layers_[0].bias;
    apply_tanh(h);
  }
  for (std::size_t l = 1; l + 1 < layers_.size(); ++l) {
    const auto prev = cur->topLeftCorner(layers_[l - 1].weight.rows(), n);
    auto h = other->topLeftCorner(layers_[l].weight.rows(), n);
    h.noalias() = layers_[l].weight * prev;
    h.colwise() += layers_[l].bias;
    apply_tanh(h);
    std::swap(cur, other);
  }
  const Layer& last = layers_.back();
  const auto prev = cur->topLeftCorner(last.weight.cols(), n);
  out.noalias() = last.weight * prev;
  out.colwise() += last.bias;
  apply_output(out, output_);
}

Network train_network(const MatrixF& x_train, const MatrixF& y_train, const MatrixF& x_val,
                      const MatrixF& y_val, OutputKind output, const TrainConfig& config,
                      TrainReport* report, const std::function<void(int, double)>& progress) {
  if (x_train.cols() == 0) throw std::invalid_argument("no training rows");
  check_data(x_train, y_train, "training data");
  check_data(x_val, y_val, "held-out data");
  if (config.batch_size <= 0 || config.max_epochs <= 0) throw std::invalid_argument("batch_size and max_epochs must be positive");

  Network net = make_network(static_cast<int>(x_train.rows()), config.hidden, static_cast<int>(y_train.rows()), output, config.seed);
  fit_normalisation(x_train, net.in_mean, net.in_scale);
  if (output == OutputKind::kLinear) fit_normalisation(y_train, net.out_mean, net.out_scale);

  const MatrixF xn = normalise(x_train, net.in_mean, net.in_scale);
  const MatrixF yn = output == OutputKind::kLinear ? normalise(y_train, net.out_mean, net.out_scale) : y_train;
  const bool have_val = x_val.cols() > 0;
  const MatrixF xvn = have_val ? normalise(x_val, net.in_mean, net.in_scale) : xn;
  const MatrixF yvn = have_val ? (output == OutputKind::kLinear ? normalise(y_val, net.out_mean, net.out_scale) : y_val) : yn;

  std::mt19937_64 rng(config.seed ^ 0x9E3779B97F4A7C15ULL);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(xn.cols()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  const Eigen::Index batch = std::min<Eigen::Index>(config.batch_size, xn.cols());
  MatrixF xb(xn.rows(), batch);
  MatrixF yb(yn.rows(), batch);
  std::vector<MatrixF> acts;
  Moments mom = zero_moments(net.layers);

  std::vector<Layer> best = net.layers;
  double best_rmse = mean_of(rmse_normalised(net.layers, output, xvn, yvn, net.out_scale));
  int best_epoch = 0;
  int epoch = 0;
  int t = 0;
  for (epoch = 1; epoch <= config.max_epochs; ++epoch) {
    // Linear decay to 10% of the step size: large steps early, fine-tuning late.
    const float lr = config.learning_rate *
                     (1.0F - 0.9F * static_cast<float>(epoch - 1) / static_cast<float>(config.max_epochs));
    std::shuffle(order.begin(), order.end(), rng);
    // Full minibatches only (the last partial one is dropped; the order changes every epoch).
    for (Eigen::Index start = 0; start + batch <= xn.cols(); start += batch) {
      for (Eigen::Index i = 0; i < batch; ++i) {
        xb.col(i) = xn.col(order[static_cast<std::size_t>(start + i)]);
        yb.col(i) = yn.col(order[static_cast<std::size_t>(start + i)]);
      }
      train_step(net.layers, output, xb, yb, acts, mom, lr, config.weight_decay, ++t);
    }
    const double val = mean_of(rmse_normalised(net.layers, output, xvn, yvn, net.out_scale));
    if (!std::isfinite(val)) throw std::runtime_error("training diverged (non-finite held-out error) at epoch " + std::to_string(epoch));
    if (val < best_rmse) {
      best_rmse = val;
      best = net.layers;
      best_epoch = epoch;
    }
    if (progress) progress(epoch, val);
    if (epoch - best_epoch >= config.patience) break;
  }
  net.layers = std::move(best);
  if (report != nullptr) {
    report->epochs = std::min(epoch, config.max_epochs);
    report->best_epoch = best_epoch;
    report->train_rmse = mean_of(rmse_normalised(net.layers, output, xn, yn, net.out_scale));
    report->validation_rmse = best_rmse;
  }
  return net;
}

VectorF rmse(const Network& net, const MatrixF& x, const MatrixF& y) {
  const MatrixF err = predict(net, x) - y;
  VectorF out(err.rows());
  for (Eigen::Index r = 0; r < err.rows(); ++r) {
    const double mse = err.row(r).cast<double>().squaredNorm() / static_cast<double>(std::max<Eigen::Index>(1, err.cols()));
    out(r) = static_cast<float>(std::sqrt(mse));
  }
  return out;
}

// ---------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------
namespace {

nlohmann::json floats_to_json(const float* data, Eigen::Index n) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < n; ++i) a.push_back(static_cast<double>(data[i]));
  return a;
}

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& reason) {
  throw std::runtime_error(where + ": " + field + ": " + reason);
}

const nlohmann::json& field(const nlohmann::json& j, const char* name, const std::string& where,
                            const std::string& path) {
  if (!j.is_object() || !j.contains(name)) bad(where, path + name, "missing");
  return j.at(name);
}

// Reads a float array of exactly `n` finite values (n < 0: any length).
VectorF floats_from_json(const nlohmann::json& a, Eigen::Index n, const std::string& where, const std::string& path) {
  if (!a.is_array()) bad(where, path, "not an array");
  if (n >= 0 && static_cast<Eigen::Index>(a.size()) != n) {
    bad(where, path, "has " + std::to_string(a.size()) + " values, expected " + std::to_string(n));
  }
  VectorF v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) bad(where, path + "[" + std::to_string(i) + "]", "not a number");
    const double d = a[i].get<double>();
    if (!std::isfinite(d)) bad(where, path + "[" + std::to_string(i) + "]", "not finite");
    // The networks run in float: 1e300 became inf there, and the file written back
    // held null (found by tests/fuzz, fuzz_world_model).
    if (std::abs(d) > static_cast<double>(std::numeric_limits<float>::max())) {
      bad(where, path + "[" + std::to_string(i) + "]", a[i].dump() + " is out of the float range");
    }
    v(static_cast<Eigen::Index>(i)) = static_cast<float>(d);
  }
  return v;
}

}  // namespace

nlohmann::json network_to_json(const Network& net) {
  nlohmann::json layers = nlohmann::json::array();
  for (const Layer& layer : net.layers) {
    // Row-major weights: one row per output unit reads naturally.
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w = layer.weight;
    layers.push_back({{"rows", w.rows()}, {"cols", w.cols()}, {"weight", floats_to_json(w.data(), w.size())},
                      {"bias", floats_to_json(layer.bias.data(), layer.bias.size())}});
  }
  return {{"output", net.output == OutputKind::kLinear ? "linear" : "logistic"},
          {"in_mean", floats_to_json(net.in_mean.data(), net.in_mean.size())},
          {"in_scale", floats_to_json(net.in_scale.data(), net.in_scale.size())},
          {"out_mean", floats_to_json(net.out_mean.data(), net.out_mean.size())},
          {"out_scale", floats_to_json(net.out_scale.data(), net.out_scale.size())},
          {"layers", layers}};
}

Network network_from_json(const nlohmann::json& j, const std::string& where) {
  Network net;
  const std::string kind = field(j, "output", where, "").is_string() ? j.at("output").get<std::string>() : "";
  if (kind == "linear") {
    net.output = OutputKind::kLinear;
  } else if (kind == "logistic") {
    net.output = OutputKind::kLogistic;
  } else {
    bad(where, "output", "must be \"linear\" or \"logistic\"");
  }
  const nlohmann::json& layers = field(j, "layers", where, "");
  if (!layers.is_array() || layers.empty()) bad(where, "layers", "must be a non-empty array");
  // The layers fix the input and output widths, so a short in_mean or out_mean is named
  // itself (read first, a short in_mean made in_scale look wrong).
  auto width = [&](const nlohmann::json& layer, const char* key) -> Eigen::Index {
    const nlohmann::json* v = layer.is_object() && layer.contains(key) ? &layer.at(key) : nullptr;
    return v != nullptr && v->is_number_integer() ? v->get<Eigen::Index>() : -1;
  };
  const Eigen::Index inputs = width(layers.front(), "cols");
  const Eigen::Index outputs = width(layers.back(), "rows");
  net.in_mean = floats_from_json(field(j, "in_mean", where, ""), inputs, where, "in_mean");
  net.in_scale = floats_from_json(field(j, "in_scale", where, ""), net.in_mean.size(), where, "in_scale");
  net.out_mean = floats_from_json(field(j, "out_mean", where, ""), outputs, where, "out_mean");
  net.out_scale = floats_from_json(field(j, "out_scale", where, ""), net.out_mean.size(), where, "out_scale");
  if ((net.in_scale.array() == 0.0F).any() || (net.out_scale.array() == 0.0F).any()) bad(where, "in_scale/out_scale", "zero scale");
  Eigen::Index prev = net.in_mean.size();
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string path = "layers[" + std::to_string(l) + "].";
    const nlohmann::json& lj = layers[l];
    const nlohmann::json& rows_j = field(lj, "rows", where, path);
    const nlohmann::json& cols_j = field(lj, "cols", where, path);
    if (!rows_j.is_number_integer() || !cols_j.is_number_integer()) bad(where, path + "rows/cols", "not integers");
    const auto rows = rows_j.get<Eigen::Index>();
    const auto cols = cols_j.get<Eigen::Index>();
    if (rows <= 0 || cols != prev) bad(where, path + "cols", "is " + std::to_string(cols) + ", expected " + std::to_string(prev));
    const VectorF w = floats_from_json(field(lj, "weight", where, path), rows * cols, where, path + "weight");
    Layer layer;
    layer.weight = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(w.data(), rows, cols);
    layer.bias = floats_from_json(field(lj, "bias", where, path), rows, where, path + "bias");
    net.layers.push_back(std::move(layer));
    prev = rows;
  }
  if (prev != net.out_mean.size()) bad(where, "layers", "last layer has " + std::to_string(prev) + " outputs, out_mean has " + std::to_string(net.out_mean.size()));
  return net;
}

}  // namespace fuzzyrl::trainer
