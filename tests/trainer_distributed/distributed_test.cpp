// The distributed engine in one process (no MPI job): it is the local engine with its
// figures, and the rank protocol's byte reader refuses cut messages by name. What
// happens across ranks is tested with real mpirun jobs (mpi_cli_test.cpp).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "trainer/distributed/cluster.hpp"
#include "trainer/distributed/distributed_engine.hpp"
#include "trainer/distributed/wire.hpp"
#include "trainer/model/mlp.hpp"
#include "trainer/model/world_model.hpp"

namespace fuzzyrl::trainer::distributed {
namespace {

std::shared_ptr<const WorldModel> random_cartpole_model() {
  nlohmann::json nets;
  for (const char* n : {"d_theta", "d_theta_dot", "d_rho", "d_rho_dot"}) {
    Network net = make_network(6, {16, 16}, 1, OutputKind::kLinear, 7);
    net.out_scale(0) = 0.05F;
    nets[n] = network_to_json(net);
  }
  nets["goal"] = network_to_json(make_network(6, {8}, 1, OutputKind::kLogistic, 8));
  const nlohmann::json j{{"format", kModelFormat}, {"format_version", kModelFormatVersion}, {"plant", "cartpole"}, {"networks", nets}};
  return parse_world_model(j.dump(), "random_model.json", "cartpole");
}

TEST(DistributedEngine, InOneProcessItIsTheLocalEngineWithItsFigures) {
  ASSERT_EQ(Cluster::get().size(), 1);
  FitnessSetup setup;
  setup.plant = "cartpole";
  setup.n_states = 7;
  setup.horizon = 40;
  setup.threads = 1;
  const auto model = random_cartpole_model();
  auto local = make_model_fitness_engine(setup, model);
  DistributedEngine spread(setup, model);

  const policy::PlantSpec& spec = spread.spec();
  std::vector<policy::CompiledPolicy> compiled;
  for (std::uint64_t s = 1; s <= 6; ++s) compiled.push_back(policy::CompiledPolicy::compile(policy::random_policy(spec, s), spec));
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& c : compiled) ptrs.push_back(&c);
  std::vector<FitnessResult> a(ptrs.size()), b(ptrs.size());
  local->evaluate(ptrs, a);
  spread.evaluate(ptrs, b);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].fitness, b[i].fitness);
    EXPECT_EQ(a[i].success_rate, b[i].success_rate);
  }
  EXPECT_EQ(spread.evaluations(), 6U);
  EXPECT_EQ(spread.model_steps(), local->model_steps());
  ASSERT_EQ(spread.rollout_returns().size(), 6U * 7U);
  for (std::size_t i = 0; i < spread.rollout_returns().size(); ++i) {
    EXPECT_EQ(spread.rollout_returns()[i], local->rollout_returns()[i]);
  }
  const RankStats& st = spread.rank_stats();
  EXPECT_EQ(st.ranks, 1);
  ASSERT_EQ(st.busy_s.size(), 1U);
  EXPECT_GT(st.busy_s[0], 0.0);
  EXPECT_EQ(st.batches, 1U);
  EXPECT_EQ(st.bytes_out, 0U);
  EXPECT_LE(st.efficiency(), 1.0 + 1e-9);
}

TEST(RankStats, EfficiencyIsBusyTimeOverRanksTimesEvaluationTime) {
  RankStats a;
  a.ranks = 2;
  a.busy_s = {3.0, 1.0};
  a.evaluate_s = 4.0;
  EXPECT_DOUBLE_EQ(a.efficiency(), 0.5);
  RankStats b;
  b.ranks = 2;
  b.busy_s = {1.0, 3.0};
  b.evaluate_s = 2.0;
  b.bytes_out = 10;
  a += b;
  EXPECT_EQ(a.busy_s, (std::vector<double>{4.0, 4.0}));
  EXPECT_DOUBLE_EQ(a.efficiency(), 8.0 / 12.0);
  EXPECT_EQ(a.bytes_out, 10U);
  EXPECT_DOUBLE_EQ(RankStats{}.efficiency(), 1.0);
  const nlohmann::json j = a.to_json();
  for (const char* k : {"ranks", "busy_s", "efficiency", "evaluate_s", "batches", "chunks", "bytes_out", "bytes_in"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
}

TEST(RankWire, ACutMessageNamesTheFieldItStoppedAt) {
  ByteWriter w;
  w.put(std::uint32_t{7});
  w.put_string("cartpole");
  const std::vector<double> values{1.0, 2.0, 3.0};
  w.put_array(values.data(), values.size());
  const std::vector<unsigned char> full = w.take();

  ByteReader r(full);
  EXPECT_EQ(r.get<std::uint32_t>("id"), 7U);
  EXPECT_EQ(r.get_string("plant"), "cartpole");
  std::vector<double> back;
  r.get_array(back, "values");
  EXPECT_EQ(back, values);
  EXPECT_TRUE(r.done());

  const std::vector<unsigned char> cut(full.begin(), full.end() - 1);
  ByteReader rc(cut);
  rc.get<std::uint32_t>("id");
  rc.get_string("plant");
  try {
    rc.get_array(back, "values");
    FAIL() << "a cut array was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'values'"), std::string::npos) << e.what();
  }
}

TEST(Cluster, ASingleProcessHasOneRankAndNoOtherToTalkTo) {
  Cluster& c = Cluster::get();
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  EXPECT_TRUE(c.coordinator());
  EXPECT_FALSE(c.try_receive(Stream::kReply).has_value());
  EXPECT_THROW(c.send(1, Stream::kCommand, {1}), std::logic_error);
  EXPECT_EQ(rank_threads(3, c), 3);
  EXPECT_GE(rank_threads(0, c), 1);
}

}  // namespace
}  // namespace fuzzyrl::trainer::distributed
