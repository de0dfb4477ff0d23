#pragma once
// The trainer node's model phase as a unit with its own state (trainer_node.hpp, step
// 2): the data set, the world model trained on it (model.json; model_r<N>.json after
// the data aggregation of round N) and the search's fitness engine on that model, over
// the ranks of an MPI job when there is one. A retrained model replaces the engine;
// its figures (pruned evaluations, rank statistics) add up over every engine.
//
// Thread contract: the node's thread only; score() runs the engine's threads inside.
// Allocates; throws std::runtime_error for bad data (check_dataset) and training errors.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "plants/dataset/dataset.hpp"
#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/policy.hpp"
#include "trainer/distributed/distributed_engine.hpp"
#include "trainer/fitness/fitness.hpp"
#include "trainer/model/world_model.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::trainer {

class SearchModel {
 public:
  // Reads and checks the data set at `data_path`, trains the plant's world model on it
  // (the model part of the config) and saves it as the run's model.json.
  SearchModel(const TrainerNodeConfig& config, const policy::PlantSpec& spec, RunFiles& run, std::string data_path);

  // The summary's "model" object: path, training seconds, evaluation on the data.
  const nlohmann::json& summary() const { return summary_; }

  // Trains a model on the data set at `data_path`, saves it as `model_path` and scores
  // from now on with it. Returns the training seconds.
  double retrain(const std::string& data_path, const std::string& model_path);

  // F~ of one policy on the current model.
  double fitness(const policy::Policy& p);
  // F~ of a batch into f; with floors, f holds each entry's floor on entry (the
  // engine may stop a rollout that can no longer beat it: FitnessEngine::evaluate).
  void score(std::span<const policy::CompiledPolicy* const> policies, std::span<double> f, bool with_floors);

  const plants::Dataset& data() const { return data_; }
  const std::string& data_path() const { return data_path_; }
  const std::string& model_path() const { return model_path_; }
  const FitnessSetup& setup() const { return setup_; }
  const ResolvedSetup& resolved() const { return resolved_; }
  // Over every engine this run used.
  std::uint64_t pruned_evaluations() const;
  distributed::RankStats rank_stats() const;

 private:
  std::shared_ptr<const WorldModel> train(const std::string& data_path);

  const TrainerNodeConfig& cfg_;
  const policy::PlantSpec& spec_;
  RunFiles& run_;
  ModelTrainConfig train_config_;
  FitnessSetup setup_;
  ResolvedSetup resolved_;
  std::string data_path_;
  plants::Dataset data_;
  std::string model_path_;
  std::shared_ptr<const WorldModel> model_;
  std::unique_ptr<distributed::DistributedEngine> engine_;
  std::uint64_t pruned_by_earlier_engines_ = 0;  // engines of the models retrained away
  distributed::RankStats ranks_of_earlier_engines_;
  nlohmann::json summary_;
};

}  // namespace fuzzyrl::trainer
