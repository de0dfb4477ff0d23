#pragma once
// The model fitness spread over the ranks of an MPI job (cluster.hpp), one engine per
// process otherwise.
//
// Rank 0 builds a DistributedEngine where a search builds its fitness engine (fpsrl,
// fgprl, the trainer's search rounds). It sends every worker the set-up, the world
// model (as its JSON text, which round-trips every double) and, for the IB, the data
// set's rows; each worker builds the same ColumnEngine. Each evaluate() then cuts the
// batch into chunks of consecutive policies (guided: each takes a share of what is
// left, so they shrink towards the end) and hands them out as ranks become free, two
// at a time per worker: rank 0 evaluates chunks on a thread of its own while its main
// thread sends chunks to idle workers and collects their answers, so with pruning
// floors (unequal costs) no rank waits for a slow one while work is left. A policy
// travels in its compiled form (CompiledPolicy::append_bytes), so every rank computes
// the same numbers; a policy's F depends on the policy and the set-up alone (the
// engine's guarantee, fitness.hpp), so the results, and everything a search makes of
// them, are the same bit for bit for any number of ranks and any chunking.
//
// A worker that does not answer a chunk within FUZZYRL_RANK_TIMEOUT seconds (default
// 120) ends the whole job (MPI_Abort) with an error naming it; a worker that dies ends
// it through the launcher, which names the rank. A worker that reports an error (its
// engine could not be built, an evaluation threw) makes the call throw
// std::runtime_error naming the rank and the error.
//
// Threads: setup.threads = 0 (all cores) becomes the host's cores shared among the
// ranks on that host, on every rank.
//
// Thread contract: as FitnessEngine (one thread at a time); MPI calls come only from
// that thread.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "trainer/distributed/cluster.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::trainer::distributed {

// Where the time of the search's evaluations went, per rank.
struct RankStats {
  int ranks = 1;
  std::vector<double> busy_s;    // per rank: seconds spent evaluating chunks
  double evaluate_s = 0;         // wall seconds inside evaluate()
  std::uint64_t batches = 0;     // evaluate() calls
  std::uint64_t chunks = 0;      // chunks handed out, all ranks
  std::uint64_t bytes_out = 0;   // sent to the workers (policies, floors, set-up)
  std::uint64_t bytes_in = 0;    // received from them (fitness, rollouts)
  // Share of the ranks' time inside evaluate() that went into evaluating:
  // sum(busy_s) / (ranks * evaluate_s); 1 when nothing was evaluated.
  double efficiency() const;
  RankStats& operator+=(const RankStats& other);
  // {"ranks", "busy_s", "efficiency", "evaluate_s", "batches", "chunks", "bytes_out", "bytes_in"}
  nlohmann::json to_json() const;
  // What a search's --json summary carries: "ranks", "busy_s", "efficiency" and
  // "scale_out" (evaluate_s, batches, chunks, bytes_out, bytes_in).
  void add_to_summary(nlohmann::json& summary) const;
};

class DistributedEngine final : public FitnessEngine {
 public:
  // Throws as make_model_fitness_engine(), or std::runtime_error naming a worker rank
  // that could not build its engine.
  DistributedEngine(const FitnessSetup& setup, std::shared_ptr<const WorldModel> model,
                    Cluster& cluster = Cluster::get());
  ~DistributedEngine() override;
  DistributedEngine(const DistributedEngine&) = delete;
  DistributedEngine& operator=(const DistributedEngine&) = delete;

  const policy::PlantSpec& spec() const override { return local_->spec(); }
  using FitnessEngine::evaluate;
  void evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                std::span<const double> floors) override;
  std::uint64_t evaluations() const override { return evaluations_; }
  std::uint64_t pruned_evaluations() const override { return pruned_; }
  std::uint64_t model_steps() const override { return model_steps_; }
  std::span<const double> rollout_returns() const override;
  std::span<const unsigned char> rollout_success() const override;

  const RankStats& rank_stats() const { return stats_; }

 private:
  void evaluate_spread(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                       std::span<const double> floors);

  Cluster& cluster_;
  std::unique_ptr<FitnessEngine> local_;
  std::uint32_t id_ = 0;
  std::size_t n_states_ = 0;
  std::uint64_t call_ = 0;
  bool rollouts_local_ = true;  // the last evaluate() ran on local_ alone
  std::vector<double> returns_;
  std::vector<unsigned char> success_;
  std::uint64_t evaluations_ = 0;
  std::uint64_t pruned_ = 0;
  std::uint64_t model_steps_ = 0;
  RankStats stats_;
};

// The search's model fitness: with setup.model_path (loaded here) or a model in memory.
std::unique_ptr<DistributedEngine> make_search_engine(const FitnessSetup& setup);
std::unique_ptr<DistributedEngine> make_search_engine(const FitnessSetup& setup,
                                                      std::shared_ptr<const WorldModel> model);

// The thread count a rank's engine uses for `threads` (0: this host's cores over the
// ranks on it).
int rank_threads(int threads, const Cluster& cluster);

// A worker rank's whole life, from main(): builds the engines rank 0 asks for,
// evaluates the chunks it sends, and returns 0 when rank 0 says stop.
// Fault injection for the tests (FUZZYRL_MPI_FAULT="hang:R" or "exit:R"): rank R hangs
// or exits at once when its first chunk arrives.
int serve(Cluster& cluster);

}  // namespace fuzzyrl::trainer::distributed
