#include "trainer/distributed/distributed_engine.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "plants/registry.hpp"
#include "trainer/distributed/wire.hpp"

namespace fuzzyrl::trainer::distributed {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Commands (rank 0 -> worker), after kCommandStop.
constexpr unsigned char kCreate = 1;    // u32 engine, set-up, model JSON, data set (or none)
constexpr unsigned char kEvaluate = 2;  // u32 engine, u64 call, u32 chunk, u8 floors?, u32 n, [f64 floors], policies
constexpr unsigned char kDrop = 3;      // u32 engine
// Replies (worker -> rank 0).
constexpr unsigned char kCreated = 1;  // u32 engine
constexpr unsigned char kResult = 2;   // u64 call, u32 chunk, f64 busy, u64 steps, results, rollouts
constexpr unsigned char kFailed = 3;   // u64 call (0: creation), u32 chunk or engine, string

// Chunk sizes (guided self-scheduling, evaluate_spread): a chunk is at least kMinChunk
// policies (enough columns to fill the engine's tiles) unless the batch has fewer than
// kChunksPerRank per rank.
constexpr std::size_t kMinChunk = 4;
constexpr std::size_t kChunksPerRank = 8;
// Chunks a worker holds at once (the one it evaluates and the next).
constexpr std::size_t kInFlight = 2;

void put_setup(ByteWriter& w, const FitnessSetup& s) {
  w.put_string(s.plant);
  w.put_string(s.data_path);
  w.put_string(state_set_name(s.states));
  w.put_string(ib_starts_name(s.ib_starts));
  w.put(s.ib_setpoint);
  w.put(static_cast<std::int32_t>(s.horizon));
  w.put(s.gamma);
  w.put(static_cast<std::int32_t>(s.n_states));
  w.put(s.seed);
  w.put(static_cast<std::int32_t>(s.threads));
  w.put(s.failure_penalty);
  w.put(s.goal_shaping);
}

FitnessSetup get_setup(ByteReader& r) {
  FitnessSetup s;
  s.plant = r.get_string("plant");
  s.data_path = r.get_string("data_path");
  s.states = parse_state_set(r.get_string("states"));
  s.ib_starts = parse_ib_starts(r.get_string("ib_starts"));
  s.ib_setpoint = r.get<double>("ib_setpoint");
  s.horizon = r.get<std::int32_t>("horizon");
  s.gamma = r.get<double>("gamma");
  s.n_states = r.get<std::int32_t>("n_states");
  s.seed = r.get<std::uint64_t>("seed");
  s.threads = r.get<std::int32_t>("threads");
  s.failure_penalty = r.get<double>("failure_penalty");
  s.goal_shaping = r.get<double>("goal_shaping");
  return s;
}

void put_dataset(ByteWriter& w, const plants::Dataset* data) {
  w.put(static_cast<std::uint8_t>(data ? 1 : 0));
  if (!data) return;
  w.put_string(data->plant);
  w.put(static_cast<std::uint64_t>(data->columns.size()));
  for (const std::string& c : data->columns) w.put_string(c);
  w.put(static_cast<std::uint64_t>(data->rows));
  w.put_array(data->values.data(), data->values.size());
}

std::shared_ptr<const plants::Dataset> get_dataset(ByteReader& r) {
  if (r.get<std::uint8_t>("has_data") == 0) return nullptr;
  auto data = std::make_shared<plants::Dataset>();
  data->plant = r.get_string("data.plant");
  const auto n = r.get<std::uint64_t>("data.columns");
  for (std::uint64_t i = 0; i < n; ++i) data->columns.push_back(r.get_string("data.column"));
  data->rows = static_cast<std::size_t>(r.get<std::uint64_t>("data.rows"));
  r.get_array(data->values, "data.values");
  if (data->values.size() != data->rows * data->columns.size()) {
    throw std::runtime_error("rank message: data set of " + std::to_string(data->values.size()) + " values for " +
                             std::to_string(data->rows) + " rows");
  }
  return data;
}

std::uint32_t next_engine_id() {
  static std::uint32_t id = 0;
  return ++id;
}

// Which worker rank hangs or exits at its first chunk (tests of the failure path).
struct Fault {
  enum Kind { kNone, kHang, kExit } kind = kNone;
  int rank = -1;
};

Fault fault_from_env() {
  const char* v = std::getenv("FUZZYRL_MPI_FAULT");
  Fault f;
  if (v == nullptr) return f;
  const std::string s = v;
  const auto colon = s.find(':');
  if (colon == std::string::npos) return f;
  const std::string kind = s.substr(0, colon);
  f.rank = std::atoi(s.c_str() + colon + 1);
  f.kind = kind == "hang" ? Fault::kHang : kind == "exit" ? Fault::kExit : Fault::kNone;
  return f;
}

[[noreturn]] void end_job_for_silent_rank(Cluster& cluster, int rank, double timeout, const std::string& what) {
  std::fprintf(stderr,
               "fuzzyrl: error: MPI rank %d did not answer within %.0f s (%s); ending the job "
               "(FUZZYRL_RANK_TIMEOUT sets the bound)\n",
               rank, timeout, what.c_str());
  cluster.abort(4);
}

}  // namespace

// ---------------------------------------------------------------------------
// RankStats
// ---------------------------------------------------------------------------
double RankStats::efficiency() const {
  double busy = 0;
  for (double b : busy_s) busy += b;
  if (!(evaluate_s > 0) || ranks <= 0) return 1.0;
  return busy / (ranks * evaluate_s);
}

RankStats& RankStats::operator+=(const RankStats& o) {
  ranks = std::max(ranks, o.ranks);
  busy_s.resize(std::max(busy_s.size(), o.busy_s.size()), 0.0);
  for (std::size_t r = 0; r < o.busy_s.size(); ++r) busy_s[r] += o.busy_s[r];
  evaluate_s += o.evaluate_s;
  batches += o.batches;
  chunks += o.chunks;
  bytes_out += o.bytes_out;
  bytes_in += o.bytes_in;
  return *this;
}

nlohmann::json RankStats::to_json() const {
  return {{"ranks", ranks},         {"busy_s", busy_s}, {"efficiency", efficiency()}, {"evaluate_s", evaluate_s},
          {"batches", batches},     {"chunks", chunks}, {"bytes_out", bytes_out},     {"bytes_in", bytes_in}};
}

void RankStats::add_to_summary(nlohmann::json& summary) const {
  summary["ranks"] = ranks;
  summary["busy_s"] = busy_s;
  summary["efficiency"] = efficiency();
  summary["scale_out"] = {{"evaluate_s", evaluate_s}, {"batches", batches}, {"chunks", chunks},
                          {"bytes_out", bytes_out}, {"bytes_in", bytes_in}};
}

int rank_threads(int threads, const Cluster& cluster) {
  if (threads > 0) return threads;
  const int cores = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(1, cluster.local_size()));
}

// ---------------------------------------------------------------------------
// Rank 0
// ---------------------------------------------------------------------------
DistributedEngine::DistributedEngine(const FitnessSetup& setup_in, std::shared_ptr<const WorldModel> model,
                                     Cluster& cluster)
    : cluster_(cluster) {
  if (!model) throw std::invalid_argument("DistributedEngine: no model");
  FitnessSetup setup = setup_in;
  const int sent_threads = setup.threads;  // each rank shares out its own host's cores
  setup.threads = rank_threads(setup.threads, cluster_);
  stats_.ranks = cluster_.size();
  stats_.busy_s.assign(static_cast<std::size_t>(cluster_.size()), 0.0);
  if (cluster_.size() == 1) {
    local_ = make_model_fitness_engine(setup, std::move(model));
    n_states_ = static_cast<std::size_t>(resolve(setup).n_states);
    return;
  }
  // Start rows of a data set (the IB's), read once here and sent (workers need no
  // shared file system).
  if (plants::plant_info(setup.plant).evaluation_starts == plants::StartStates::kDatasetRows && !setup.data &&
      !setup.data_path.empty()) {
    setup.data = std::make_shared<const plants::Dataset>(plants::read_dataset(setup.data_path));
  }
  id_ = next_engine_id();
  ByteWriter w;
  w.put(kCreate);
  w.put(id_);
  FitnessSetup sent = setup;
  sent.threads = sent_threads;
  put_setup(w, sent);
  w.put_string(world_model_to_json(*model));
  put_dataset(w, setup.data.get());
  const std::vector<unsigned char> create = w.take();
  for (int r = 1; r < cluster_.size(); ++r) {
    cluster_.send(r, Stream::kCommand, create);
    stats_.bytes_out += create.size();
  }
  local_ = make_model_fitness_engine(setup, std::move(model));  // while the workers build theirs
  n_states_ = static_cast<std::size_t>(resolve(setup).n_states);

  const double timeout = rank_timeout_s();
  const auto t0 = Clock::now();
  std::vector<bool> ready(static_cast<std::size_t>(cluster_.size()), false);
  ready[0] = true;
  int waiting = cluster_.size() - 1;
  std::string failure;
  Backoff backoff;
  while (waiting > 0) {
    auto m = cluster_.try_receive(Stream::kReply);
    if (!m) {
      if (seconds_since(t0) > timeout) {
        for (int r = 1; r < cluster_.size(); ++r) {
          if (!ready[static_cast<std::size_t>(r)]) end_job_for_silent_rank(cluster_, r, timeout, "building its engine");
        }
      }
      backoff.idle();
      continue;
    }
    stats_.bytes_in += m->bytes.size();
    ByteReader in(m->bytes);
    const auto kind = in.get<unsigned char>("kind");
    if (kind == kCreated && in.get<std::uint32_t>("engine") == id_) {
      ready[static_cast<std::size_t>(m->source)] = true;
      --waiting;
    } else if (kind == kFailed && in.get<std::uint64_t>("call") == 0 && in.get<std::uint32_t>("engine") == id_) {
      ready[static_cast<std::size_t>(m->source)] = true;
      --waiting;
      if (failure.empty()) failure = "MPI rank " + std::to_string(m->source) + ": " + in.get_string("error");
    }
    // Anything else is a late answer to an earlier engine's call: dropped.
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

DistributedEngine::~DistributedEngine() {
  if (id_ == 0) return;
  try {
    ByteWriter w;
    w.put(kDrop);
    w.put(id_);
    const std::vector<unsigned char> drop = w.take();
    for (int r = 1; r < cluster_.size(); ++r) cluster_.send(r, Stream::kCommand, drop);
  } catch (...) {
    // The job is ending; the workers go with it.
  }
}

std::span<const double> DistributedEngine::rollout_returns() const {
  return rollouts_local_ ? local_->rollout_returns() : std::span<const double>(returns_);
}
std::span<const unsigned char> DistributedEngine::rollout_success() const {
  return rollouts_local_ ? local_->rollout_success() : std::span<const unsigned char>(success_);
}

void DistributedEngine::evaluate(std::span<const policy::CompiledPolicy* const> policies, std::span<FitnessResult> out,
                                 std::span<const double> floors) {
  if (out.size() != policies.size()) throw std::invalid_argument("evaluate: one result per policy");
  if (!floors.empty() && floors.size() != policies.size()) throw std::invalid_argument("evaluate: one floor per policy");
  const auto t0 = Clock::now();
  if (cluster_.size() == 1 || policies.empty()) {
    const std::uint64_t steps0 = local_->model_steps();
    local_->evaluate(policies, out, floors);
    rollouts_local_ = true;
    model_steps_ += local_->model_steps() - steps0;
    stats_.busy_s[0] += seconds_since(t0);
    ++stats_.chunks;
  } else {
    evaluate_spread(policies, out, floors);
  }
  evaluations_ += policies.size();
  for (const FitnessResult& r : out) pruned_ += r.pruned ? 1 : 0;
  stats_.evaluate_s += seconds_since(t0);
  ++stats_.batches;
}

void DistributedEngine::evaluate_spread(std::span<const policy::CompiledPolicy* const> policies,
                                        std::span<FitnessResult> out, std::span<const double> floors) {
  const std::size_t n = policies.size();
  const std::size_t S = n_states_;
  const auto ranks = static_cast<std::size_t>(cluster_.size());
  // Guided self-scheduling: each chunk takes 1 / (2 ranks) of what is left (the first
  // one n / (2 ranks)), but at least kMinChunk policies where the batch allows; the
  // chunks shrink as the batch runs out, so the ranks finish close together.
  const std::size_t min_chunk = std::max<std::size_t>(1, std::min(kMinChunk, n / (kChunksPerRank * ranks)));
  const std::uint64_t call = ++call_;
  rollouts_local_ = false;
  returns_.assign(n * S, 0.0);
  success_.assign(n * S, 0);

  // Every policy's bytes once; a chunk's message is a slice of them.
  std::vector<unsigned char> blob;
  std::vector<std::size_t> offset(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    offset[i] = blob.size();
    policies[i]->append_bytes(blob);
  }
  offset[n] = blob.size();

  std::mutex mutex;
  std::size_t next = 0;                 // first policy not handed out
  std::vector<std::size_t> chunk_begin;  // chunk c is [chunk_begin[c], chunk_begin[c + 1])
  chunk_begin.reserve(n + 1);
  chunk_begin.push_back(0);
  auto take = [&]() -> std::optional<std::size_t> {
    std::lock_guard lock(mutex);
    if (next >= n) return std::nullopt;
    const std::size_t left = n - next;
    next += std::min(left, std::max(min_chunk, (left + 2 * ranks - 1) / (2 * ranks)));
    chunk_begin.push_back(next);
    return chunk_begin.size() - 2;
  };
  auto begin_of = [&](std::size_t c) {
    std::lock_guard lock(mutex);
    return chunk_begin[c];
  };
  auto end_of = [&](std::size_t c) {
    std::lock_guard lock(mutex);
    return chunk_begin[c + 1];
  };

  // Rank 0's own share, on a thread of its own so that this one keeps the workers fed
  // (started once the workers have their first chunks).
  std::exception_ptr local_error;
  double local_busy = 0;
  std::uint64_t local_steps = 0;
  std::size_t local_chunks = 0;
  auto local_share = [&] {
    try {
      while (auto c = take()) {
        const auto tc = Clock::now();
        const std::size_t b = begin_of(*c), e = end_of(*c);
        const std::uint64_t steps0 = local_->model_steps();
        local_->evaluate(policies.subspan(b, e - b), out.subspan(b, e - b),
                         floors.empty() ? floors : floors.subspan(b, e - b));
        local_steps += local_->model_steps() - steps0;
        const auto ret = local_->rollout_returns();
        const auto suc = local_->rollout_success();
        std::copy(ret.begin(), ret.end(), returns_.begin() + static_cast<std::ptrdiff_t>(b * S));
        std::copy(suc.begin(), suc.end(), success_.begin() + static_cast<std::ptrdiff_t>(b * S));
        local_busy += seconds_since(tc);
        ++local_chunks;
      }
    } catch (...) {
      local_error = std::current_exception();
      std::lock_guard lock(mutex);
      next = n;  // hand out nothing more
    }
  };

  // Each worker holds up to kInFlight chunks, so it starts the next one the moment it
  // answers one, without waiting for this thread to notice the answer; near the end of
  // the batch only one, so that no rank sits on work another could be doing.
  auto in_flight = [&]() -> std::size_t {
    std::lock_guard lock(mutex);
    return n - next >= 2 * ranks * min_chunk ? kInFlight : 1;
  };
  struct Worker {
    std::deque<std::size_t> chunks;  // sent, not yet answered, in order
    Clock::time_point heard;         // last answer, or when its queue last filled from empty
  };
  std::vector<Worker> workers(ranks);
  std::size_t remote_chunks = 0;
  auto hand_out = [&](int r) {
    const auto c = take();
    if (!c) return false;
    const std::size_t b = begin_of(*c), e = end_of(*c);
    ByteWriter w;
    w.put(kEvaluate);
    w.put(id_);
    w.put(call);
    w.put(static_cast<std::uint32_t>(*c));
    w.put(static_cast<std::uint8_t>(floors.empty() ? 0 : 1));
    w.put(static_cast<std::uint32_t>(e - b));
    if (!floors.empty()) w.put_array(floors.data() + b, e - b);
    w.put_array(blob.data() + offset[b], offset[e] - offset[b]);
    stats_.bytes_out += w.bytes().size();
    cluster_.send(r, Stream::kCommand, w.take());
    Worker& wk = workers[static_cast<std::size_t>(r)];
    if (wk.chunks.empty()) wk.heard = Clock::now();
    wk.chunks.push_back(*c);
    ++remote_chunks;
    return true;
  };

  const double timeout = rank_timeout_s();
  std::string failure;
  Backoff backoff;
  // The workers' first chunks go out before rank 0 starts on its own: their answers
  // take longer to come back, and every worker takes part even in a small batch.
  for (std::size_t k = 0; k < kInFlight; ++k) {
    for (int r = 1; r < cluster_.size(); ++r) {
      if (workers[static_cast<std::size_t>(r)].chunks.size() < in_flight()) hand_out(r);
    }
  }
  std::thread local(local_share);
  try {
    for (;;) {
      bool progressed = false;
      while (auto m = cluster_.try_receive(Stream::kReply)) {
        progressed = true;
        stats_.bytes_in += m->bytes.size();
        ByteReader in(m->bytes);
        const auto kind = in.get<unsigned char>("kind");
        if (kind != kResult && kind != kFailed) continue;
        if (in.get<std::uint64_t>("call") != call) continue;  // a late answer to an earlier call
        const std::size_t c = in.get<std::uint32_t>("chunk");
        Worker& wk = workers[static_cast<std::size_t>(m->source)];
        if (wk.chunks.empty() || wk.chunks.front() != c) continue;
        wk.chunks.pop_front();
        wk.heard = Clock::now();
        if (kind == kFailed) {
          if (failure.empty()) failure = "MPI rank " + std::to_string(m->source) + ": " + in.get_string("error");
          std::lock_guard lock(mutex);
          next = n;
          continue;
        }
        const std::size_t b = begin_of(c), e = end_of(c);
        stats_.busy_s[static_cast<std::size_t>(m->source)] += in.get<double>("busy");
        model_steps_ += in.get<std::uint64_t>("steps");
        for (std::size_t i = b; i < e; ++i) {
          out[i].fitness = in.get<double>("fitness");
          out[i].success_rate = in.get<double>("success_rate");
          out[i].pruned = in.get<std::uint8_t>("pruned") != 0;
        }
        std::vector<double> ret;
        std::vector<unsigned char> suc;
        in.get_array(ret, "returns");
        in.get_array(suc, "success");
        if (ret.size() != (e - b) * S || suc.size() != (e - b) * S) {
          throw std::runtime_error("MPI rank " + std::to_string(m->source) + ": rollouts of the wrong size");
        }
        std::copy(ret.begin(), ret.end(), returns_.begin() + static_cast<std::ptrdiff_t>(b * S));
        std::copy(suc.begin(), suc.end(), success_.begin() + static_cast<std::ptrdiff_t>(b * S));
      }
      bool any_out = false;
      for (int r = 1; r < cluster_.size(); ++r) {
        Worker& wk = workers[static_cast<std::size_t>(r)];
        while (wk.chunks.size() < in_flight() && failure.empty() && hand_out(r)) progressed = true;
        if (!wk.chunks.empty()) {
          any_out = true;
          if (seconds_since(wk.heard) > timeout) {
            const std::size_t c = wk.chunks.front();
            end_job_for_silent_rank(cluster_, r, timeout,
                                    "a chunk of " + std::to_string(end_of(c) - begin_of(c)) + " policies");
          }
        }
      }
      bool all_taken;
      {
        std::lock_guard lock(mutex);
        all_taken = next >= n;
      }
      if (all_taken && !any_out) break;
      if (progressed) {
        backoff.reset();
      } else {
        backoff.idle();
      }
    }
  } catch (...) {
    local.join();
    throw;
  }
  local.join();
  model_steps_ += local_steps;
  stats_.busy_s[0] += local_busy;
  stats_.chunks += remote_chunks + local_chunks;
  if (local_error) std::rethrow_exception(local_error);
  if (!failure.empty()) throw std::runtime_error(failure);
}

std::unique_ptr<DistributedEngine> make_search_engine(const FitnessSetup& setup) {
  if (setup.model_path.empty()) throw std::invalid_argument("make_search_engine: no model file");
  std::shared_ptr<const WorldModel> model = load_world_model(setup.model_path, setup.plant);
  return make_search_engine(setup, std::move(model));
}

std::unique_ptr<DistributedEngine> make_search_engine(const FitnessSetup& setup,
                                                      std::shared_ptr<const WorldModel> model) {
  return std::make_unique<DistributedEngine>(setup, std::move(model));
}

// ---------------------------------------------------------------------------
// Workers
// ---------------------------------------------------------------------------
namespace {

void reply_failed(Cluster& cluster, std::uint64_t call, std::uint32_t id, const std::string& what) {
  ByteWriter w;
  w.put(kFailed);
  w.put(call);
  w.put(id);
  w.put_string(what);
  cluster.send(0, Stream::kReply, w.take());
}

}  // namespace

int serve(Cluster& cluster) {
  std::map<std::uint32_t, std::unique_ptr<FitnessEngine>> engines;
  const Fault fault = fault_from_env();
  Backoff backoff;
  for (;;) {
    auto m = cluster.try_receive(Stream::kCommand);
    if (!m) {
      cluster.sends_pending();  // keep earlier replies moving
      backoff.idle();
      continue;
    }
    backoff.reset();
    ByteReader in(m->bytes);
    std::uint64_t call = 0;      // 0 until an evaluation's call is read: a creation's failure
    std::uint32_t answer_id = 0;  // the engine (creation) or the chunk (evaluation) a failure answers
    try {
      const auto kind = in.get<unsigned char>("kind");
      if (kind == kCommandStop) {
        cluster.finish();
        return 0;
      }
      const auto id = in.get<std::uint32_t>("engine");
      answer_id = id;
      if (kind == kCreate) {
        FitnessSetup setup = get_setup(in);
        const std::string model_json = in.get_string("model");
        setup.data = get_dataset(in);
        setup.threads = rank_threads(setup.threads, cluster);
        std::shared_ptr<const WorldModel> model = parse_world_model(model_json, "rank 0's model", setup.plant);
        engines[id] = make_model_fitness_engine(setup, std::move(model));
        ByteWriter w;
        w.put(kCreated);
        w.put(id);
        cluster.send(0, Stream::kReply, w.take());
      } else if (kind == kDrop) {
        engines.erase(id);
      } else if (kind == kEvaluate) {
        call = in.get<std::uint64_t>("call");
        const auto chunk = in.get<std::uint32_t>("chunk");
        answer_id = chunk;
        if (fault.rank == cluster.rank() && fault.kind == Fault::kExit) std::_Exit(7);
        while (fault.rank == cluster.rank() && fault.kind == Fault::kHang) std::this_thread::sleep_for(std::chrono::seconds(1));
        const auto it = engines.find(id);
        if (it == engines.end()) throw std::runtime_error("no engine " + std::to_string(id) + " on this rank");
        const auto t0 = Clock::now();
        const bool has_floors = in.get<std::uint8_t>("has_floors") != 0;
        const auto count = in.get<std::uint32_t>("count");
        std::vector<double> floors;
        if (has_floors) in.get_array(floors, "floors");
        std::vector<unsigned char> bytes;
        in.get_array(bytes, "policies");
        std::vector<policy::CompiledPolicy> compiled;
        compiled.reserve(count);
        const unsigned char* p = bytes.data();
        for (std::uint32_t i = 0; i < count; ++i) compiled.push_back(policy::CompiledPolicy::from_bytes(&p, bytes.data() + bytes.size()));
        std::vector<const policy::CompiledPolicy*> ptrs;
        for (const auto& c : compiled) ptrs.push_back(&c);
        std::vector<FitnessResult> results(count);
        FitnessEngine& engine = *it->second;
        const std::uint64_t steps0 = engine.model_steps();
        engine.evaluate(ptrs, results, floors);
        ByteWriter w;
        w.put(kResult);
        w.put(call);
        w.put(chunk);
        w.put(seconds_since(t0));
        w.put(engine.model_steps() - steps0);
        for (const FitnessResult& r : results) {
          w.put(r.fitness);
          w.put(r.success_rate);
          w.put(static_cast<std::uint8_t>(r.pruned ? 1 : 0));
        }
        const auto ret = engine.rollout_returns();
        const auto suc = engine.rollout_success();
        w.put_array(ret.data(), ret.size());
        w.put_array(suc.data(), suc.size());
        cluster.send(0, Stream::kReply, w.take());
      } else {
        throw std::runtime_error("unknown command " + std::to_string(kind));
      }
    } catch (const std::exception& e) {
      reply_failed(cluster, call, answer_id, e.what());
    }
  }
}

}  // namespace fuzzyrl::trainer::distributed
