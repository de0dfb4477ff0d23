// The plant registry: its entries are complete and agree with the plants they make,
// and the per-plant tables of the layers above (the policy runtime's spec, the wire
// id) have an entry for every registered plant, so a new plant cannot be half known.
#include "plants/registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/plant_ids.hpp"
#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::plants {
namespace {

TEST(PlantsRegistry, EveryEntryIsCompleteAndMakesItsPlant) {
  ASSERT_FALSE(plant_registry().empty());
  std::set<std::string> names;
  for (const PlantInfo& info : plant_registry()) {
    SCOPED_TRACE(info.name);
    EXPECT_TRUE(names.insert(info.name).second) << "a name registered twice";
    EXPECT_FALSE(info.title.empty());
    ASSERT_NE(info.make, nullptr);
    const auto plant = info.make();
    EXPECT_EQ(plant->name(), info.name);
    EXPECT_EQ(make_plant(info.name)->name(), info.name);
    EXPECT_GE(info.history, 1);
    EXPECT_GT(info.horizon, 0);
    EXPECT_GT(info.gamma, 0.0);
    EXPECT_LE(info.gamma, 1.0);
    EXPECT_EQ(info.paper_dataset.plant, info.name);
    EXPECT_EQ(paper_dataset_config(info.name).steps, info.paper_dataset.steps);
    EXPECT_EQ(info.observation_is_state, plant->full_state_names() == plant->observation_names());
    if (info.evaluation_starts == StartStates::kPlantReset) {
      EXPECT_NE(info.draw_evaluation_start, nullptr);
    }
    EXPECT_EQ(&plant_info(info.name), find_plant_info(info.name));
  }
  EXPECT_EQ(plant_names().size(), plant_registry().size());
}

TEST(PlantsRegistry, AnUnknownPlantIsRefusedNamingTheKnownOnes) {
  EXPECT_EQ(find_plant_info("no_such_plant"), nullptr);
  try {
    (void)plant_info("no_such_plant");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no_such_plant"), std::string::npos) << what;
    for (const std::string& name : plant_names()) EXPECT_NE(what.find(name), std::string::npos) << what;
  }
  EXPECT_THROW((void)make_plant("no_such_plant"), std::invalid_argument);
  EXPECT_THROW((void)paper_dataset_config("no_such_plant"), std::invalid_argument);
}

// The policy runtime keeps its own spec table (a controller runs without the plant
// simulators): it must know every registered plant, with the plant's observation
// names repeated over the registry's history and the plant's actions in order.
TEST(PlantsRegistry, ThePolicyRuntimeHasTheSpecOfEveryPlant) {
  for (const PlantInfo& info : plant_registry()) {
    SCOPED_TRACE(info.name);
    const policy::PlantSpec* spec = policy::find_plant_spec(info.name);
    ASSERT_NE(spec, nullptr);
    const auto plant = info.make();
    EXPECT_EQ(spec->history, info.history);
    ASSERT_EQ(spec->inputs.size(), plant->observation_names().size() * static_cast<std::size_t>(info.history));
    ASSERT_EQ(spec->actions.size(), plant->action_names().size());
    for (std::size_t a = 0; a < spec->actions.size(); ++a) {
      EXPECT_EQ(spec->actions[a].name, plant->action_names()[a]);
      EXPECT_EQ(spec->actions[a].low, plant->action_ranges()[a].low);
      EXPECT_EQ(spec->actions[a].high, plant->action_ranges()[a].high);
    }
    for (const std::string& obs : plant->observation_names()) {
      EXPECT_GE(spec->input_index(info.history > 1 ? obs + "@0" : obs), 0) << obs;
    }
  }
}

TEST(PlantsRegistry, EveryPlantHasItsOwnWireId) {
  std::set<std::uint32_t> ids;
  for (const PlantInfo& info : plant_registry()) {
    const std::uint32_t id = dds::plant_wire_id(info.name);
    EXPECT_NE(id, 0u) << info.name;
    EXPECT_TRUE(ids.insert(id).second) << info.name << " shares its wire id";
  }
}

// A goal plant rewards 0 or -1 and nothing else, which the penalty count, the success
// rule and pruning rely on.
TEST(PlantsRegistry, AGoalPlantRewardsZeroOrMinusOne) {
  for (const PlantInfo& info : plant_registry()) {
    if (!info.has_goal) continue;
    SCOPED_TRACE(info.name);
    const auto plant = info.make();
    const auto state = plant->make_state();
    std::vector<double> obs(plant->observation_names().size()), action(plant->action_names().size());
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int episode = 0; episode < 5; ++episode) {
      plant->reset(*state, static_cast<std::uint64_t>(episode) + 1);
      for (int t = 0; t < 200; ++t) {
        for (std::size_t a = 0; a < action.size(); ++a) {
          const Range r = plant->action_ranges()[a];
          action[a] = r.low + (r.high - r.low) * unit(rng);
        }
        const StepResult res = plant->step(*state, action, obs);
        ASSERT_EQ(res.status, StepStatus::kOk);
        EXPECT_TRUE(res.reward == 0.0 || res.reward == -1.0) << res.reward;
      }
    }
  }
}

// The evaluation start states come from the entry's draw: finite, of the plant's
// full-state size, inside the observation ranges the plant declares.
TEST(PlantsRegistry, EvaluationStartsAreFiniteStatesOfThePlant) {
  for (const PlantInfo& info : plant_registry()) {
    if (info.evaluation_starts != StartStates::kPlantReset) continue;
    SCOPED_TRACE(info.name);
    const auto plant = info.make();
    std::mt19937_64 rng(3);
    const std::function<double()> unit = [&rng] { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); };
    std::vector<double> state(plant->full_state_size(), 0.0);
    for (int i = 0; i < 100; ++i) {
      std::fill(state.begin(), state.end(), 0.0);
      info.draw_evaluation_start(unit, state);
      const auto s = plant->make_state();
      plant->set_full_state(*s, state, 1);  // throws for a bad entry
      for (std::size_t k = 0; k < state.size() && k < plant->observation_ranges().size(); ++k) {
        EXPECT_TRUE(std::isfinite(state[k]));
        EXPECT_GE(state[k], plant->observation_ranges()[k].low);
        EXPECT_LE(state[k], plant->observation_ranges()[k].high);
      }
    }
  }
}

}  // namespace
}  // namespace fuzzyrl::plants
