// PSO-P labelling on a world model whose best first action is known, then AMIFS on
// the labels. The model is a small analytic WorldModel (a test double of the model
// interface): the state is held and the reward is -((a - 10 theta) / 30)^2, so the
// optimal open-loop action at every step is 10 theta (within [-30, 30]).
#include "trainer/fpsrl/psop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "trainer/fpsrl/amifs.hpp"

namespace fuzzyrl::trainer {
namespace {

class TargetModel final : public WorldModel {
 public:
  const std::string& plant() const override { return plant_; }
  std::size_t state_size() const override { return 4; }
  std::size_t action_size() const override { return 1; }
  std::vector<std::string> predicted() const override { return {}; }
  std::unique_ptr<ModelWorkspace> make_workspace(int capacity) const override {
    return std::make_unique<Workspace>(capacity);
  }
  void step(ModelWorkspace&, int n, const double* states, const double* actions, double* next,
            double* rewards) const override {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 4; ++j) next[i * 4 + j] = states[i * 4 + j];
      const double err = (actions[i] - 10.0 * states[i * 4]) / 30.0;
      rewards[i] = -err * err;
    }
  }
  bool in_goal(const double*) const override { return false; }
  double flops_per_step() const override { return 4.0; }
  nlohmann::json networks_json() const override { return nlohmann::json::object(); }

 private:
  struct Workspace final : ModelWorkspace {
    explicit Workspace(int c) : c_(c) {}
    int capacity() const override { return c_; }
    int c_;
  };
  std::string plant_ = "cartpole";
};

// 4 trajectories x 25 rows of cart-pole-shaped data; theta spans [-2, 2].
plants::Dataset make_data() {
  plants::Dataset d;
  d.plant = "cartpole";
  d.columns = {"traj", "step", "theta", "theta_dot", "rho", "rho_dot"};
  for (int t = 0; t < 4; ++t) {
    for (int s = 0; s < 25; ++s) {
      const double theta = -2.0 + 4.0 * ((t * 25 + s) * 37 % 100) / 99.0;
      d.values.insert(d.values.end(), {double(t), double(s), theta, std::sin(3.0 * s), 0.1 * t, -0.2 * s});
      ++d.rows;
    }
  }
  return d;
}

TEST(PsopTest, FirstActionOfTheBestSequenceLabelsTheState) {
  const TargetModel model;
  const plants::Dataset data = make_data();
  PsopConfig config;
  config.states = 40;
  config.horizon = 3;
  config.particles = 20;
  config.iterations = 60;
  config.threads = 1;
  const PsopLabels labels = psop_label(model, data, config);
  ASSERT_EQ(labels.rows.size(), 40u);
  EXPECT_EQ(labels.model_steps, 40u * 20u * 60u * 3u);
  for (std::size_t i = 0; i < labels.rows.size(); ++i) {
    const double theta = labels.states[i * 4];
    EXPECT_NEAR(labels.actions[i], 10.0 * theta, 0.5) << "state " << i;
    EXPECT_GT(labels.returns[i], -1e-3);
  }
  // The subsample holds distinct rows.
  std::vector<std::size_t> rows = labels.rows;
  std::sort(rows.begin(), rows.end());
  EXPECT_EQ(std::unique(rows.begin(), rows.end()), rows.end());

  // Labels do not depend on the number of threads.
  config.threads = 2;
  const PsopLabels again = psop_label(model, data, config);
  EXPECT_EQ(again.rows, labels.rows);
  EXPECT_EQ(again.actions, labels.actions);

  // AMIFS on the labels finds theta, the only input the action depends on.
  const DiscretisedFeatures f = discretise_features(labels.states, labels.rows.size(), 4, 5);
  const auto steps = amifs_select(f, labels.actions, AmifsOptions{5, 1});
  EXPECT_EQ(steps[0].feature, 0u);
}

TEST(PsopTest, RejectsImpossibleRequests) {
  const TargetModel model;
  const plants::Dataset data = make_data();
  PsopConfig config;
  config.states = 1000;  // more than the 100 rows
  EXPECT_THROW(psop_label(model, data, config), std::invalid_argument);
  config.states = 10;
  config.horizon = 0;
  EXPECT_THROW(psop_label(model, data, config), std::invalid_argument);
  plants::Dataset other = data;
  other.plant = "ib";
  config.horizon = 2;
  EXPECT_THROW(psop_label(model, other, config), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
