// IB world models side by side: window-network layouts (trainer/model/ib_model.hpp)
// and a small recurrent network (an Elman RNN trained here with truncated
// backpropagation through time and Adam), on the same data set and held-out
// trajectories, each reported with the same one-step and open-loop K-step RMSE of c
// and f as `fuzzyrl model eval`. One JSON object on stdout, progress on stderr.
//
//   trainer_ib_model_experiment --data ib.csv [--seed 1] [--epochs 80]
//       [--variants window,features:10,features:10:1] [--rnn 1] [--rnn-hidden 32]
//       [--rnn-epochs 40] [--rnn-inputs features|raw] [--threads 2] [--save-dir DIR]
//
// A variant is LAYOUT[:LAGS[:ROLLOUT_ROUNDS]]. The RNN sees one time step at a time:
// "features": the lag-0 part of the features layout (v, g, h, p, the action, the new
// steerings, he, log oc, fb, the 13 goldstone penalties, the c residual and f
// ratio of the current step) and predicts the same residual/ratio targets with the
// same clamps as the window network; "raw": v, g, h, p, c, f, the action and the new
// steerings, predicting c and f. Open loop it feeds back its own c and f, as the
// window model does.
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "plants/ib/ib_steering.hpp"
#include "trainer/model/ib_model.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {
namespace {

struct Args {
  std::string data;
  std::uint64_t seed = 1;
  int epochs = 0;  // 0: the default IB budget
  std::string variants = "window,features:10";
  bool rnn = true;
  int rnn_hidden = 32;
  int rnn_epochs = 40;
  std::string rnn_inputs = "features";
  int threads = 2;
  std::string save_dir;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const std::string v = argv[i + 1];
    if (k == "--data") a.data = v;
    else if (k == "--seed") a.seed = std::stoull(v);
    else if (k == "--epochs") a.epochs = std::stoi(v);
    else if (k == "--variants") a.variants = v;
    else if (k == "--rnn") a.rnn = v != "0";
    else if (k == "--rnn-hidden") a.rnn_hidden = std::stoi(v);
    else if (k == "--rnn-epochs") a.rnn_epochs = std::stoi(v);
    else if (k == "--rnn-inputs") a.rnn_inputs = v;
    else if (k == "--threads") a.threads = std::stoi(v);
    else if (k == "--save-dir") a.save_dir = v;
    else throw std::invalid_argument("unknown option " + k);
  }
  if (a.data.empty()) throw std::invalid_argument("--data FILE.csv is required");
  if (a.rnn_inputs != "features" && a.rnn_inputs != "raw") throw std::invalid_argument("--rnn-inputs: features or raw");
  return a;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

nlohmann::json summary(const nlohmann::json& eval) {
  nlohmann::json s;
  for (const char* q : {"c", "f", "reward"}) s[q] = eval["quantities"][q];
  return s;
}

// ---------------------------------------------------------------------------
// Elman RNN: h_t = tanh(Wx x_t + Wh h_{t-1} + b), y_t = Wy h_t + by, in normalised
// units. Double precision (training is small).
// ---------------------------------------------------------------------------
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

constexpr int kFeatLags = 1;  // the features layout with one lag: the current c, f
// Lag-0 steerings (3), then everything from p on (see ib_model.hpp's layout order).
constexpr int kFeatP = 3 * kIbHistoryLen;

struct Rnn {
  Mat wx, wh, wy;
  Vec b, by;
  Vec x_mean, x_scale, y_mean, y_scale;
};

struct Step {  // per-step RNN input from a window and the action, and the clamp data
  Vec x;
  double oc_next = 0;
  double fb_next = 0;
};

class RnnIo {
 public:
  explicit RnnIo(bool features) : features_(features), buf_(static_cast<std::size_t>(ib_network_inputs(IbInputs::kFeatures, kFeatLags))) {}
  int inputs() const { return features_ ? 3 + static_cast<int>(buf_.size()) - kFeatP : 12; }

  void input(const double* w, const double* a, double* x, double& oc_next, double& fb_next) {
    oc_next = ib_operational_cost(w, -1);
    const double v = plants::ib_next_velocity(w[0], a[0]);
    const double g = plants::ib_next_gain(w[1], a[1]);
    const double h = plants::ib_next_shift(w[2], a[2]);
    fb_next = ib_basic_fatigue(v, g);
    if (features_) {
      ib_features(IbInputs::kFeatures, kFeatLags, w, a, buf_.data());
      int j = 0;
      for (int k = 0; k < 3; ++k) x[j++] = buf_[static_cast<std::size_t>(k)];
      for (std::size_t k = kFeatP; k < buf_.size(); ++k) x[j++] = buf_[k];
    } else {
      for (int k = 0; k < 6; ++k) x[k] = w[k];
      for (int k = 0; k < 3; ++k) x[6 + k] = std::clamp(a[k], -1.0, 1.0);
      x[9] = v;
      x[10] = g;
      x[11] = h;
    }
  }
  // Training targets from the recorded next c, f.
  void target(double next_c, double next_f, double oc, double fb, double* y) const {
    if (features_) {
      y[0] = next_c - oc;
      y[1] = next_f / (fb + 1.0);
    } else {
      y[0] = next_c;
      y[1] = next_f;
    }
  }
  // c, f from the (de-normalised) outputs, with the window model's clamps.
  void output(const double* y, double oc, double fb, double& c, double& f) const {
    if (features_) {
      c = oc + std::clamp(y[0], 0.0, 25.0 * (1.0 + 1.2303));
      f = std::clamp((fb + 1.0) * y[1], fb / 3.0, fb);
    } else {
      c = std::max(0.0, y[0]);
      f = std::max(0.0, y[1]);
    }
  }

 private:
  bool features_;
  std::vector<float> buf_;
};

// The next window: exact v, g, h, p held, c and f given, older lags shifted.
void advance(const double* w, const double* a, double c, double f, double* out) {
  std::copy(w, w + (kIbWindowSize - kIbObsCount), out + kIbObsCount);
  out[0] = plants::ib_next_velocity(w[0], a[0]);
  out[1] = plants::ib_next_gain(w[1], a[1]);
  out[2] = plants::ib_next_shift(w[2], a[2]);
  out[3] = w[3];
  out[4] = c;
  out[5] = f;
}

struct SeqData {
  const plants::Dataset* d;
  std::vector<TrajectoryRange> trajs;
  int act[3];
  int nc, nf;
};

// Trains the RNN on chunks of the training trajectories with scheduled sampling
// (the fed-back c, f are the network's own with a probability rising to 1 over the
// second half of the epochs, past a 30-step warm-up), gradients truncated at the
// chunk start and not taken through the fed-back values.
Rnn train_rnn(const SeqData& sd, const std::vector<int>& train_trajs, RnnIo& io, int hidden, int epochs, std::uint64_t seed,
              double* seconds_cpu) {
  const double t0 = cpu_seconds();
  const plants::Dataset& d = *sd.d;
  const int nin = io.inputs();
  constexpr int kChunk = 80;
  constexpr int kWarm = 30;
  constexpr int kBatch = 32;
  std::mt19937_64 rng(seed);
  // Chunk starts (every 40 rows).
  std::vector<std::pair<int, std::size_t>> chunks;
  for (int t : train_trajs) {
    const TrajectoryRange& tr = sd.trajs[static_cast<std::size_t>(t)];
    for (std::size_t r = tr.begin; r + kChunk <= tr.end; r += 40) chunks.emplace_back(t, r);
  }
  // Normalisation from teacher-forced inputs and targets of all training rows.
  Rnn net;
  {
    Vec sx = Vec::Zero(nin), sx2 = Vec::Zero(nin), sy = Vec::Zero(2), sy2 = Vec::Zero(2);
    std::vector<double> w(kIbWindowSize), x(static_cast<std::size_t>(nin));
    double n = 0;
    for (int t : train_trajs) {
      const TrajectoryRange& tr = sd.trajs[static_cast<std::size_t>(t)];
      for (std::size_t r = tr.begin; r < tr.end; ++r) {
        ib_window(d, r, tr.begin, w.data());
        const double a[3] = {d.at(r, sd.act[0]), d.at(r, sd.act[1]), d.at(r, sd.act[2])};
        double oc = 0, fb = 0, y[2];
        io.input(w.data(), a, x.data(), oc, fb);
        io.target(d.at(r, sd.nc), d.at(r, sd.nf), oc, fb, y);
        const Eigen::Map<const Vec> xv(x.data(), nin);
        sx += xv;
        sx2 += xv.cwiseProduct(xv);
        sy += Eigen::Map<const Vec>(y, 2);
        sy2 += Eigen::Map<const Vec>(y, 2).cwiseProduct(Eigen::Map<const Vec>(y, 2));
        n += 1;
      }
    }
    net.x_mean = sx / n;
    net.x_scale = (sx2 / n - net.x_mean.cwiseProduct(net.x_mean)).cwiseMax(0.0).cwiseSqrt().unaryExpr([](double s) { return s > 1e-9 ? s : 1.0; });
    net.y_mean = sy / n;
    net.y_scale = (sy2 / n - net.y_mean.cwiseProduct(net.y_mean)).cwiseMax(0.0).cwiseSqrt().unaryExpr([](double s) { return s > 1e-9 ? s : 1.0; });
  }
  std::normal_distribution<double> nd(0.0, 1.0);
  auto init = [&](int r, int c, double s) {
    Mat m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = s * nd(rng);
    return m;
  };
  net.wx = init(hidden, nin, 1.0 / std::sqrt(static_cast<double>(nin)));
  net.wh = init(hidden, hidden, 0.5 / std::sqrt(static_cast<double>(hidden)));
  net.wy = init(2, hidden, 1.0 / std::sqrt(static_cast<double>(hidden)));
  net.b = Vec::Zero(hidden);
  net.by = Vec::Zero(2);
  // Adam state.
  std::array<Mat, 5> m1{Mat::Zero(hidden, nin), Mat::Zero(hidden, hidden), Mat::Zero(2, hidden), Mat::Zero(hidden, 1), Mat::Zero(2, 1)};
  std::array<Mat, 5> m2 = m1;
  int t_adam = 0;
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  std::vector<Mat> xs(kChunk), hs(kChunk + 1), ys(kChunk), ts(kChunk);
  std::vector<double> win(static_cast<std::size_t>(kBatch) * kIbWindowSize), nxt(win.size()), xb(static_cast<std::size_t>(nin));
  for (int epoch = 0; epoch < epochs; ++epoch) {
    const double lr = 3e-3 * (1.0 - 0.9 * epoch / std::max(1, epochs));
    const double p_own = epoch < epochs / 2 ? 0.0 : std::min(1.0, (epoch - epochs / 2 + 1) / std::max(1.0, epochs / 4.0));
    std::shuffle(chunks.begin(), chunks.end(), rng);
    double loss_sum = 0;
    for (std::size_t c0 = 0; c0 + kBatch <= chunks.size(); c0 += kBatch) {
      // Forward over the chunk, batch columns.
      for (int b = 0; b < kBatch; ++b) {
        const auto& ch = chunks[c0 + static_cast<std::size_t>(b)];
        ib_window(d, ch.second, sd.trajs[static_cast<std::size_t>(ch.first)].begin, &win[static_cast<std::size_t>(b) * kIbWindowSize]);
      }
      hs[0] = Mat::Zero(hidden, kBatch);
      for (int k = 0; k < kChunk; ++k) {
        xs[static_cast<std::size_t>(k)].resize(nin, kBatch);
        ts[static_cast<std::size_t>(k)].resize(2, kBatch);
        std::vector<double> ocs(kBatch), fbs(kBatch);
        for (int b = 0; b < kBatch; ++b) {
          const std::size_t r = chunks[c0 + static_cast<std::size_t>(b)].second + static_cast<std::size_t>(k);
          const double a[3] = {d.at(r, sd.act[0]), d.at(r, sd.act[1]), d.at(r, sd.act[2])};
          double y[2];
          io.input(&win[static_cast<std::size_t>(b) * kIbWindowSize], a, xb.data(), ocs[static_cast<std::size_t>(b)], fbs[static_cast<std::size_t>(b)]);
          io.target(d.at(r, sd.nc), d.at(r, sd.nf), ocs[static_cast<std::size_t>(b)], fbs[static_cast<std::size_t>(b)], y);
          xs[static_cast<std::size_t>(k)].col(b) = (Eigen::Map<const Vec>(xb.data(), nin) - net.x_mean).cwiseQuotient(net.x_scale);
          // Entry by entry: GCC 12 with AVX-512 reports Eigen's 64-byte packet path over
          // a 2-entry Map as out of bounds (-Warray-bounds), a path that never runs.
          for (int j = 0; j < 2; ++j) ts[static_cast<std::size_t>(k)](j, b) = (y[j] - net.y_mean(j)) / net.y_scale(j);
        }
        hs[static_cast<std::size_t>(k) + 1] = ((net.wx * xs[static_cast<std::size_t>(k)] + net.wh * hs[static_cast<std::size_t>(k)]).colwise() + net.b).array().tanh();
        ys[static_cast<std::size_t>(k)] = (net.wy * hs[static_cast<std::size_t>(k) + 1]).colwise() + net.by;
        // Next windows: recorded c, f, or (scheduled sampling) the network's own.
        for (int b = 0; b < kBatch; ++b) {
          const std::size_t r = chunks[c0 + static_cast<std::size_t>(b)].second + static_cast<std::size_t>(k);
          const double a[3] = {d.at(r, sd.act[0]), d.at(r, sd.act[1]), d.at(r, sd.act[2])};
          double c = d.at(r, sd.nc), f = d.at(r, sd.nf);
          if (k >= kWarm && u01(rng) < p_own) {
            const Vec y = ys[static_cast<std::size_t>(k)].col(b).cwiseProduct(net.y_scale) + net.y_mean;
            io.output(y.data(), ocs[static_cast<std::size_t>(b)], fbs[static_cast<std::size_t>(b)], c, f);
          }
          advance(&win[static_cast<std::size_t>(b) * kIbWindowSize], a, c, f, &nxt[static_cast<std::size_t>(b) * kIbWindowSize]);
        }
        std::swap(win, nxt);
      }
      // Backward (loss on every step after the first 5: the state needs a few steps).
      std::array<Mat, 5> g{Mat::Zero(hidden, nin), Mat::Zero(hidden, hidden), Mat::Zero(2, hidden), Mat::Zero(hidden, 1), Mat::Zero(2, 1)};
      Mat dh_next = Mat::Zero(hidden, kBatch);
      const double norm = 1.0 / (static_cast<double>(kBatch) * (kChunk - 5));
      for (int k = kChunk - 1; k >= 0; --k) {
        Mat dy = Mat::Zero(2, kBatch);
        if (k >= 5) {
          dy = (ys[static_cast<std::size_t>(k)] - ts[static_cast<std::size_t>(k)]) * norm;
          loss_sum += (ys[static_cast<std::size_t>(k)] - ts[static_cast<std::size_t>(k)]).squaredNorm();
        }
        g[2] += dy * hs[static_cast<std::size_t>(k) + 1].transpose();
        g[4] += dy.rowwise().sum();
        const Mat dh = net.wy.transpose() * dy + dh_next;
        const Mat dz = dh.cwiseProduct((1.0 - hs[static_cast<std::size_t>(k) + 1].array().square()).matrix());
        g[0] += dz * xs[static_cast<std::size_t>(k)].transpose();
        g[1] += dz * hs[static_cast<std::size_t>(k)].transpose();
        g[3] += dz.rowwise().sum();
        dh_next = net.wh.transpose() * dz;
      }
      double gn = 0;
      for (const Mat& x : g) gn += x.squaredNorm();
      gn = std::sqrt(gn);
      const double clip = gn > 1.0 ? 1.0 / gn : 1.0;
      ++t_adam;
      const double b1 = 0.9, b2 = 0.999;
      const double c1 = 1.0 - std::pow(b1, t_adam), c2 = 1.0 - std::pow(b2, t_adam);
      std::array<Mat*, 5> params{&net.wx, &net.wh, &net.wy, nullptr, nullptr};
      for (std::size_t i = 0; i < 5; ++i) {
        const Mat gi = g[i] * clip;
        m1[i] = b1 * m1[i] + (1 - b1) * gi;
        m2[i] = b2 * m2[i] + (1 - b2) * gi.cwiseProduct(gi);
        const Mat step = lr * (m1[i] / c1).cwiseQuotient(((m2[i] / c2).cwiseSqrt().array() + 1e-8).matrix());
        if (i < 3) {
          *params[i] -= step;
        } else if (i == 3) {
          net.b -= step.col(0);
        } else {
          net.by -= step.col(0);
        }
      }
    }
    if (epoch % 5 == 0 || epoch + 1 == epochs) {
      std::fprintf(stderr, "rnn: epoch %d, train loss %.4f (normalised), p_own %.2f\n", epoch + 1,
                   loss_sum / std::max<double>(1.0, static_cast<double>(chunks.size() / kBatch * kBatch) * (kChunk - 5) * 2),
                   p_own);
    }
  }
  *seconds_cpu = cpu_seconds() - t0;
  return net;
}

// One RNN step for one sequence: hidden h updated in place, c and f returned.
void rnn_step(const Rnn& net, RnnIo& io, const double* w, const double* a, Vec& h, std::vector<double>& xb, double& c, double& f) {
  double oc = 0, fb = 0;
  io.input(w, a, xb.data(), oc, fb);
  const Vec x = (Eigen::Map<const Vec>(xb.data(), static_cast<Eigen::Index>(xb.size())) - net.x_mean).cwiseQuotient(net.x_scale);
  h = (net.wx * x + net.wh * h + net.b).array().tanh();
  const Vec y = (net.wy * h + net.by).cwiseProduct(net.y_scale) + net.y_mean;
  io.output(y.data(), oc, fb, c, f);
}

// The same measures as evaluate_world_model on the held-out trajectories.
nlohmann::json evaluate_rnn(const Rnn& net, const SeqData& sd, const std::vector<int>& eval_trajs, RnnIo& io, int k_steps) {
  const plants::Dataset& d = *sd.d;
  std::vector<double> w(kIbWindowSize), nw(w.size()), xb(static_cast<std::size_t>(io.inputs()));
  const Eigen::Index hidden = net.wh.rows();
  double one_c = 0, one_f = 0, one_r = 0;
  std::size_t one_n = 0;
  double ol_c = 0, ol_f = 0, ol_r = 0, at_c = 0, at_f = 0, at_r = 0;
  std::size_t ol_n = 0, at_n = 0;
  auto action = [&](std::size_t r, double* a) {
    for (int j = 0; j < 3; ++j) a[j] = d.at(r, sd.act[j]);
  };
  const int rw = d.column("reward");
  for (int t : eval_trajs) {
    const TrajectoryRange& tr = sd.trajs[static_cast<std::size_t>(t)];
    // One step: teacher forced along the whole trajectory.
    Vec h = Vec::Zero(hidden);
    for (std::size_t r = tr.begin; r < tr.end; ++r) {
      ib_window(d, r, tr.begin, w.data());
      double a[3], c = 0, f = 0;
      action(r, a);
      rnn_step(net, io, w.data(), a, h, xb, c, f);
      const double ec = c - d.at(r, sd.nc), ef = f - d.at(r, sd.nf), er = (-c - 3 * f) - d.at(r, rw);
      one_c += ec * ec;
      one_f += ef * ef;
      one_r += er * er;
      ++one_n;
    }
    // Open loop from the same starts as evaluate_world_model: warm up on the 29
    // rows before the start (the window model's window), then K steps on its own.
    const auto stride = static_cast<std::size_t>(std::max(1, k_steps / 2));
    for (std::size_t s = tr.begin + kIbHistoryLen - 1; s + static_cast<std::size_t>(k_steps) <= tr.end; s += stride) {
      h = Vec::Zero(hidden);
      for (std::size_t r = s - (kIbHistoryLen - 1); r < s; ++r) {
        ib_window(d, r, tr.begin, w.data());
        double a[3], c = 0, f = 0;
        action(r, a);
        rnn_step(net, io, w.data(), a, h, xb, c, f);
      }
      ib_window(d, s, tr.begin, w.data());
      for (int k = 0; k < k_steps; ++k) {
        const std::size_t r = s + static_cast<std::size_t>(k);
        double a[3], c = 0, f = 0;
        action(r, a);
        rnn_step(net, io, w.data(), a, h, xb, c, f);
        const double ec = c - d.at(r, sd.nc), ef = f - d.at(r, sd.nf), er = (-c - 3 * f) - d.at(r, rw);
        ol_c += ec * ec;
        ol_f += ef * ef;
        ol_r += er * er;
        ++ol_n;
        if (k == k_steps - 1) {
          at_c += ec * ec;
          at_f += ef * ef;
          at_r += er * er;
          ++at_n;
        }
        advance(w.data(), a, c, f, nw.data());
        std::swap(w, nw);
      }
    }
  }
  auto q = [](double one, std::size_t n1, double ol, std::size_t n2, double at, std::size_t n3) {
    return nlohmann::json{{"one_step_rmse", std::sqrt(one / static_cast<double>(std::max<std::size_t>(1, n1)))},
                          {"open_loop_rmse", std::sqrt(ol / static_cast<double>(std::max<std::size_t>(1, n2)))},
                          {"open_loop_rmse_at_k", std::sqrt(at / static_cast<double>(std::max<std::size_t>(1, n3)))}};
  };
  return {{"c", q(one_c, one_n, ol_c, ol_n, at_c, at_n)},
          {"f", q(one_f, one_n, ol_f, ol_n, at_f, at_n)},
          {"reward", q(one_r, one_n, ol_r, ol_n, at_r, at_n)}};
}

int run(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const plants::Dataset data = plants::read_dataset(a.data);
  check_dataset(data, "ib", a.data);
  nlohmann::json out{{"data", a.data}, {"rows", data.rows}, {"seed", a.seed}, {"variants", nlohmann::json::array()}};
  std::vector<int> val_trajs;
  for (const std::string& spec : split(a.variants, ',')) {
    const std::vector<std::string> parts = split(spec, ':');
    ModelTrainConfig c = default_train_config("ib");
    c.seed = a.seed;
    c.threads = a.threads;
    if (a.epochs > 0) c.net.max_epochs = a.epochs;
    c.ib_inputs = parts.at(0);
    if (parts.size() > 1) c.ib_lags = std::stoi(parts[1]);
    if (parts.size() > 2) c.ib_rollout_rounds = std::stoi(parts[2]);
    std::fprintf(stderr, "== %s\n", spec.c_str());
    const double t0 = cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    const auto model = train_world_model(data, a.data, c, [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); });
    const double cpu = cpu_seconds() - t0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const nlohmann::json eval = evaluate_world_model(*model, data, 100);
    val_trajs = model->training["validation_trajectories"].get<std::vector<int>>();
    // Rollout cost: 100 states x 100 steps, CPU time per state-step (one thread).
    double step_us = 0;
    {
      constexpr int kN = 100;
      std::vector<double> s(static_cast<std::size_t>(kN) * kIbWindowSize), nx(s.size()), act(kN * 3, 0.1), rw(kN);
      const std::vector<TrajectoryRange> trs = trajectories(data);
      for (int i = 0; i < kN; ++i) {
        const TrajectoryRange& tr = trs[static_cast<std::size_t>(i) % trs.size()];
        ib_window(data, tr.begin + 50 + static_cast<std::size_t>(i), tr.begin, &s[static_cast<std::size_t>(i) * kIbWindowSize]);
      }
      auto ws = model->make_workspace(kN);
      const double c0 = cpu_seconds();
      for (int k = 0; k < 100; ++k) {
        model->step(*ws, kN, s.data(), act.data(), nx.data(), rw.data());
        std::swap(s, nx);
      }
      step_us = (cpu_seconds() - c0) * 1e6 / (100.0 * kN);
    }
    nlohmann::json row{{"variant", spec}, {"train_cpu_s", cpu}, {"train_wall_s", wall}, {"eval", summary(eval)},
                       {"step_cpu_us_per_state", step_us},
                       {"network_inputs", ib_network_inputs(ib_inputs_from_name(c.ib_inputs), c.ib_inputs == "window" ? 0 : c.ib_lags)}};
    if (!a.save_dir.empty()) {
      std::string name = spec;
      std::replace(name.begin(), name.end(), ':', '_');
      const std::string path = a.save_dir + "/ib_" + name + ".json";
      save_world_model(*model, path);
      row["saved"] = path;
    }
    std::fprintf(stderr, "  %s: c one-step %.2f open-loop %.2f (at K %.2f); f one-step %.2f open-loop %.2f (at K %.2f); %.0f s CPU; step %.2f us/state\n",
                 spec.c_str(), eval["quantities"]["c"]["one_step_rmse"].get<double>(), eval["quantities"]["c"]["open_loop_rmse"].get<double>(),
                 eval["quantities"]["c"]["open_loop_rmse_at_k"].get<double>(), eval["quantities"]["f"]["one_step_rmse"].get<double>(),
                 eval["quantities"]["f"]["open_loop_rmse"].get<double>(), eval["quantities"]["f"]["open_loop_rmse_at_k"].get<double>(), cpu, step_us);
    out["variants"].push_back(row);
  }
  if (a.rnn) {
    SeqData sd{&data, trajectories(data), {data.column("delta_v"), data.column("delta_g"), data.column("delta_h")},
               data.column("next_c"), data.column("next_f")};
    if (val_trajs.empty()) throw std::invalid_argument("--rnn needs at least one window variant (for the held-out split)");
    std::vector<int> train_trajs;
    for (int t = 0; t < static_cast<int>(sd.trajs.size()); ++t) {
      if (!std::binary_search(val_trajs.begin(), val_trajs.end(), t)) train_trajs.push_back(t);
    }
    RnnIo io(a.rnn_inputs == "features");
    std::fprintf(stderr, "== rnn (%s inputs, %d hidden, %d epochs)\n", a.rnn_inputs.c_str(), a.rnn_hidden, a.rnn_epochs);
    double cpu = 0;
    const auto w0 = std::chrono::steady_clock::now();
    const Rnn net = train_rnn(sd, train_trajs, io, a.rnn_hidden, a.rnn_epochs, a.seed, &cpu);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const nlohmann::json eval = evaluate_rnn(net, sd, val_trajs, io, 100);
    std::fprintf(stderr, "  rnn: c one-step %.2f open-loop %.2f (at K %.2f); f one-step %.2f open-loop %.2f (at K %.2f); %.0f s CPU\n",
                 eval["c"]["one_step_rmse"].get<double>(), eval["c"]["open_loop_rmse"].get<double>(), eval["c"]["open_loop_rmse_at_k"].get<double>(),
                 eval["f"]["one_step_rmse"].get<double>(), eval["f"]["open_loop_rmse"].get<double>(), eval["f"]["open_loop_rmse_at_k"].get<double>(), cpu);
    out["rnn"] = {{"inputs", a.rnn_inputs}, {"hidden", a.rnn_hidden}, {"epochs", a.rnn_epochs}, {"train_cpu_s", cpu},
                  {"train_wall_s", wall}, {"eval", eval}};
  }
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}

}  // namespace
}  // namespace fuzzyrl::trainer

int main(int argc, char** argv) {
  try {
    return fuzzyrl::trainer::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trainer_ib_model_experiment: %s\n", e.what());
    return 2;
  }
}
