#include "trainer/node/search_model.hpp"

#include <utility>
#include <vector>

#include "plants/registry.hpp"

namespace fuzzyrl::trainer {

SearchModel::SearchModel(const TrainerNodeConfig& config, const policy::PlantSpec& spec, RunFiles& run,
                         std::string data_path)
    : cfg_(config), spec_(spec), run_(run), train_config_(default_train_config(config.plant)), data_path_(std::move(data_path)) {
  train_config_.seed = cfg_.seed;
  train_config_.threads = cfg_.threads;
  if (cfg_.model.epochs > 0) train_config_.net.max_epochs = cfg_.model.epochs;
  if (cfg_.model.patience > 0) train_config_.net.patience = cfg_.model.patience;
  setup_.plant = cfg_.plant;
  setup_.n_states = cfg_.fitness.n_states;
  setup_.horizon = cfg_.fitness.horizon;
  setup_.gamma = cfg_.fitness.gamma;
  setup_.seed = cfg_.seed;
  setup_.threads = cfg_.threads;
  setup_.failure_penalty = cfg_.fitness.failure_penalty;
  setup_.goal_shaping = cfg_.fitness.goal_shaping;
  if (plants::plant_info(cfg_.plant).evaluation_starts == plants::StartStates::kDatasetRows) {
    setup_.data_path = data_path_;  // the IB's start states
    setup_.ib_starts = cfg_.fitness.ib_starts;
    setup_.ib_setpoint = cfg_.fitness.ib_setpoint;
  }
  resolved_ = resolve(setup_);

  run_.event("phase", {{"phase", "model"}});
  const double t_model = run_.elapsed();
  model_ = train(data_path_);
  model_path_ = run_.path("model.json").string();
  save_world_model(*model_, model_path_);
  const nlohmann::json evaluation = evaluate_world_model(*model_, data_);
  run_.event("model", {{"seconds", run_.elapsed() - t_model}, {"path", model_path_}});
  summary_ = {{"path", model_path_}, {"seconds", run_.elapsed() - t_model}, {"evaluation", evaluation}};
  engine_ = distributed::make_search_engine(setup_, model_);
}

std::shared_ptr<const WorldModel> SearchModel::train(const std::string& data_path) {
  plants::Dataset data = plants::read_dataset(data_path);
  check_dataset(data, cfg_.plant, data_path);
  run_.say("trainer: training the world model on " + std::to_string(data.rows) + " rows (max " +
           std::to_string(train_config_.net.max_epochs) + " epochs)");
  std::shared_ptr<const WorldModel> model = train_world_model(
      data, data_path, train_config_, [this](const std::string& line) { run_.say("trainer: model: " + line); });
  data_ = std::move(data);
  data_path_ = data_path;
  return model;
}

double SearchModel::retrain(const std::string& data_path, const std::string& model_path) {
  const double t0 = run_.elapsed();
  std::shared_ptr<const WorldModel> retrained = train(data_path);
  save_world_model(*retrained, model_path);
  model_ = std::move(retrained);
  model_path_ = model_path;
  pruned_by_earlier_engines_ += engine_->pruned_evaluations();
  ranks_of_earlier_engines_ += engine_->rank_stats();
  engine_.reset();  // its workers' engines go before the new ones come
  engine_ = distributed::make_search_engine(setup_, model_);
  return run_.elapsed() - t0;
}

double SearchModel::fitness(const policy::Policy& p) {
  const auto c = policy::CompiledPolicy::compile(p, spec_);
  const policy::CompiledPolicy* ptr = &c;
  FitnessResult r;
  engine_->evaluate(std::span<const policy::CompiledPolicy* const>(&ptr, 1), std::span<FitnessResult>(&r, 1));
  return r.fitness;
}

void SearchModel::score(std::span<const policy::CompiledPolicy* const> policies, std::span<double> f, bool with_floors) {
  std::vector<FitnessResult> r(policies.size());
  engine_->evaluate(policies, r, with_floors ? std::vector<double>(f.begin(), f.end()) : std::vector<double>{});
  for (std::size_t i = 0; i < policies.size(); ++i) f[i] = r[i].fitness;
}

std::uint64_t SearchModel::pruned_evaluations() const { return pruned_by_earlier_engines_ + engine_->pruned_evaluations(); }

distributed::RankStats SearchModel::rank_stats() const {
  distributed::RankStats ranks = ranks_of_earlier_engines_;
  ranks += engine_->rank_stats();
  return ranks;
}

}  // namespace fuzzyrl::trainer
