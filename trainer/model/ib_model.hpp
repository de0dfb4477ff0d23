#pragma once
// The Industrial Benchmark world model (paper 3.2): internal to trainer/model, used
// by world_model.cpp's train/parse dispatch, the tests and the IB model experiment.
//
// The model state is the policy's 180-value window (index 6k + j, j in v, g, h, p,
// c, f, lag k = 0..29). v, g, h follow the benchmark's exact rules
// (plants/ib/ib_steering.hpp), p is held; two networks predict the next c and f.
// Two input layouts ("options.inputs" of the model file):
//
//   window   (format 1 files, no "options"): the 180-value window, the clipped
//            action and the three new steerings (186 inputs); the networks predict
//            c and f themselves. Diverges open loop (its own c feeds back through
//            the window and c spans 0..5000); kept so old model files still load.
//   features (the default since it was measured, docs/notes/ib_model.md): exact
//            functions of the window and action that the benchmark's equations
//            (IB_SPEC.md §6) make available without any hidden state:
//              v, g, h at lags 0..29, p, the clipped action, the new v, g, h, the new
//              effective shift he, the delayed operational cost oc of the next step
//              (a weighted mean of exp((2p + 2.5g + 4v)/100) at lags 4..8), the
//              basic fatigue fb(new v, new g), the 13 goldstone penalties P_j(he),
//              and for lags k < `lags` the consumption residual c_k - oc_k and the
//              fatigue ratio f_k / (fb_k + 1).
//            The c network predicts the residual c - oc, the f network the ratio
//            f / (fb + 1). The benchmark bounds both: the noise-free consumption is
//            oc + 25 (1 + P) with P in [-1, 1.2302], and f = fb (1 + 2m) / 3 with m in
//            [0, 1]; the step clamps the predictions into those bands, so a rollout
//            can drift within them but never run away.
//
// Thread contract as WorldModel: the model is immutable, a workspace per thread,
// step() allocation-free and non-throwing.
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer {

inline constexpr int kIbHistoryLen = 30;
inline constexpr int kIbObsCount = 6;  // v, g, h, p, c, f
inline constexpr int kIbWindowSize = kIbHistoryLen * kIbObsCount;
inline constexpr int kIbMaxFeedbackLags = 21;  // c_k - oc_k needs coc at lags k+5..k+9 <= 29

enum class IbInputs { kWindow, kFeatures };
const char* ib_inputs_name(IbInputs inputs);
// Throws std::runtime_error for an unknown name.
IbInputs ib_inputs_from_name(const std::string& name);

// Network inputs of one layout (see above).
int ib_network_inputs(IbInputs inputs, int lags);

// The delayed operational cost of the observation at lag `lag` of the window
// (lag -1: of the next step), exact (IB_SPEC.md §6.4-6.5). lag in [-1, 20].
double ib_operational_cost(const double* window, int lag);
// Basic fatigue fb(v, g) (IB_SPEC.md §6.3).
double ib_basic_fatigue(double v, double g);

// Network inputs of one state (window + action) into `out` (ib_network_inputs()
// floats). Real-time safe.
void ib_features(IbInputs inputs, int lags, const double* window, const double* action, float* out);

// The IB world model, with its networks and layout.
std::unique_ptr<WorldModel> make_ib_model(Network c, Network f, IbInputs inputs, int lags);

struct IbTrained {
  std::unique_ptr<WorldModel> model;
  nlohmann::json networks;  // per network: epochs, best epoch, errors, rows (the file's training.networks)
};

// Trains the IB model on the given rows (row_traj_begin: per data-set row, the first
// row of its trajectory) with config.net and config.ib_inputs / ib_lags /
// ib_rollout_rounds (a rollout round rolls the model along the training
// trajectories and refits f on the recorded rows plus the visited windows, which
// hold the model's own c and f; early stopping stays on the recorded held-out rows).
// The data set has been checked. `progress` gets epoch and "done" lines. Throws
// std::runtime_error naming a bad ib_* value.
IbTrained train_ib_model(const plants::Dataset& data, const std::vector<std::size_t>& train_rows,
                         const std::vector<std::size_t>& val_rows, const std::vector<std::size_t>& row_traj_begin,
                         const ModelTrainConfig& config, const std::function<void(const std::string&)>& progress);

// The IB model of a parsed model file (plant "ib"): networks "c", "f" and the
// optional "options" ({"inputs": "window"|"features", "lags": L}). Throws
// std::runtime_error "WHERE: field: reason".
std::unique_ptr<WorldModel> parse_ib_model(const nlohmann::json& file, const std::string& where);

}  // namespace fuzzyrl::trainer
