// Networks: training reduces the error, fused inference matches, JSON is bit-exact.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "trainer/model/mlp.hpp"

namespace fuzzyrl::trainer {
namespace {

// y = sin(2 x0) + 0.5 x1^2 on [-1, 1]^2, n samples.
void make_data(int n, std::uint64_t seed, MatrixF& x, MatrixF& y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  x.resize(2, n);
  y.resize(1, n);
  for (int i = 0; i < n; ++i) {
    x(0, i) = u(rng);
    x(1, i) = u(rng) * 10.0F + 5.0F;  // a shifted, scaled input: normalisation must handle it
    const float x1 = (x(1, i) - 5.0F) / 10.0F;
    y(0, i) = 100.0F * (std::sin(2.0F * x(0, i)) + 0.5F * x1 * x1) + 7.0F;
  }
}

TEST(Mlp, TrainingFitsASmoothFunction) {
  MatrixF xt, yt, xv, yv;
  make_data(2000, 1, xt, yt);
  make_data(500, 2, xv, yv);
  TrainConfig config;
  config.hidden = {16, 16};
  config.max_epochs = 60;
  config.patience = 60;
  TrainReport report;
  const Network net = train_network(xt, yt, xv, yv, OutputKind::kLinear, config, &report);
  // Target std is ~70; a useful fit is far below it.
  EXPECT_LT(report.validation_rmse, 5.0);
  EXPECT_NEAR(rmse(net, xv, yv)(0), report.validation_rmse, 0.05 * report.validation_rmse + 1e-3);
  EXPECT_GE(report.best_epoch, 1);
}

TEST(Mlp, SameSeedSameNetwork) {
  MatrixF xt, yt;
  make_data(300, 3, xt, yt);
  TrainConfig config;
  config.hidden = {8};
  config.max_epochs = 5;
  const Network a = train_network(xt, yt, xt, yt, OutputKind::kLinear, config);
  const Network b = train_network(xt, yt, xt, yt, OutputKind::kLinear, config);
  config.seed = 2;
  const Network c = train_network(xt, yt, xt, yt, OutputKind::kLinear, config);
  EXPECT_EQ(a.layers[0].weight, b.layers[0].weight);
  EXPECT_NE(a.layers[0].weight, c.layers[0].weight);
}

TEST(Mlp, LogisticOutputLearnsAProbability) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  MatrixF x(1, 2000), y(1, 2000);
  for (int i = 0; i < 2000; ++i) {
    x(0, i) = u(rng);
    y(0, i) = std::abs(x(0, i)) < 0.3F ? 1.0F : 0.0F;
  }
  TrainConfig config;
  config.hidden = {16};
  config.max_epochs = 80;
  const Network net = train_network(x, y, x, y, OutputKind::kLogistic, config);
  MatrixF probe(1, 2);
  probe << 0.0F, 0.9F;
  const MatrixF p = predict(net, probe);
  EXPECT_GT(p(0, 0), 0.8F);
  EXPECT_LT(p(0, 1), 0.2F);
  EXPECT_TRUE((p.array() >= 0.0F).all() && (p.array() <= 1.0F).all());
}

TEST(Mlp, FusedForwardMatchesPredict) {
  MatrixF xt, yt;
  make_data(400, 5, xt, yt);
  TrainConfig config;
  config.hidden = {12, 7};
  config.max_epochs = 3;
  const Network net = train_network(xt, yt, xt, yt, OutputKind::kLinear, config);
  const FusedNetwork fused(net);
  MlpWorkspace ws(fused.max_width(), 400);
  MatrixF out(1, 400);
  fused.forward(xt, ws, out);
  const MatrixF ref = predict(net, xt);
  EXPECT_LT((out - ref).cwiseAbs().maxCoeff(), 1e-3F * (1.0F + ref.cwiseAbs().maxCoeff()));
}

TEST(Mlp, JsonRoundTripIsBitExact) {
  Network net = make_network(5, {9, 4}, 2, OutputKind::kLinear, 11);
  net.in_mean << 0.1F, -3.3F, 1e-7F, 12345.678F, 0.0F;
  net.in_scale << 1.0F, 0.3F, 2e-5F, 7.0F, 1.0F / 3.0F;
  net.out_mean << -0.2F, 4.0F;
  net.out_scale << 3.1F, 1e-3F;
  const std::string text = network_to_json(net).dump();
  const Network back = network_from_json(nlohmann::json::parse(text), "test");
  ASSERT_EQ(back.layers.size(), net.layers.size());
  for (std::size_t l = 0; l < net.layers.size(); ++l) {
    EXPECT_EQ(back.layers[l].weight, net.layers[l].weight);
    EXPECT_EQ(back.layers[l].bias, net.layers[l].bias);
  }
  EXPECT_EQ(back.in_mean, net.in_mean);
  EXPECT_EQ(back.in_scale, net.in_scale);
  EXPECT_EQ(back.out_mean, net.out_mean);
  EXPECT_EQ(back.out_scale, net.out_scale);
  EXPECT_EQ(network_to_json(back).dump(), text);
}

TEST(Mlp, JsonRejectsWrongShapes) {
  const Network net = make_network(3, {4}, 1, OutputKind::kLinear, 1);
  nlohmann::json j = network_to_json(net);
  j["layers"][1]["cols"] = 5;
  EXPECT_THROW(
      {
        try {
          network_from_json(j, "m.json");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("layers[1].cols"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  nlohmann::json k = network_to_json(net);
  k["in_scale"][0] = "x";
  EXPECT_THROW(network_from_json(k, "m.json"), std::runtime_error);
}

// Found by tests/fuzz (fuzz_world_model): a weight of 1e300 is finite as a double but
// became inf as the float the network runs in, and the model written back held null.
TEST(Mlp, JsonRejectsValuesBeyondTheFloatRange) {
  const Network net = make_network(3, {4}, 1, OutputKind::kLinear, 1);
  for (const double big : {1e300, -1e39, 3.5e38}) {
    nlohmann::json j = network_to_json(net);
    j["layers"][0]["weight"][2] = big;
    try {
      network_from_json(j, "m.json");
      ADD_FAILURE() << big << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("m.json: layers[0].weight[2]: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("is out of the float range"), std::string::npos) << e.what();
    }
  }
  // The largest float itself still reads.
  nlohmann::json j = network_to_json(net);
  j["layers"][0]["weight"][2] = static_cast<double>(std::numeric_limits<float>::max());
  EXPECT_EQ(network_from_json(j, "m.json").layers[0].weight(0, 2), std::numeric_limits<float>::max());
}

TEST(Mlp, TrainingRefusesNonFiniteData) {
  MatrixF x = MatrixF::Ones(2, 10), y = MatrixF::Ones(1, 10);
  x(1, 3) = std::nanf("");
  EXPECT_THROW(train_network(x, y, x, y, OutputKind::kLinear, TrainConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::trainer
