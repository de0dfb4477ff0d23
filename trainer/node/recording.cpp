#include "trainer/node/recording.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "trainer/node/exploration.hpp"

namespace fuzzyrl::trainer {

using Clock = std::chrono::steady_clock;

Recording::Recording(const TrainerNodeConfig& config, const plants::Plant& plant, RunFiles& run,
                     std::function<bool()> stopped)
    : cfg_(config), plant_(plant), run_(run), stopped_(std::move(stopped)) {}

nlohmann::json Recording::record(Deployment& deploy, const std::string& path) {
  LiveLink* const link = deploy.link();
  if (link == nullptr) throw std::runtime_error("record needs DDS (the node is offline)");
  policy::Policy explore = exploration_policy(cfg_.plant, cfg_.data.exploration, cfg_.seed, 0);
  run_.event("phase", {{"phase", "explore"}});
  // Recording starts before the swap so no transition of the new version is missed;
  // only actions tagged with the exploration version are kept.
  link->set_recording(true);
  const std::string outcome = deploy.publish(explore, {{"method", "exploration"}, {"seed", cfg_.seed},
                                                       {"exploration", exploration_name(cfg_.data.exploration)},
                                                       {"note", exploration_note(cfg_.data.exploration)}});
  if (outcome != "live") throw std::runtime_error("the exploration policy did not go live: " + outcome);
  exploration_version_ = deploy.active()->version;
  run_.say("trainer: recording " + num(cfg_.data.record_seconds) + " s of exploration from the topics");
  run_.event("phase", {{"phase", "record"}, {"seconds", cfg_.data.record_seconds}});
  const auto until =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(cfg_.data.record_seconds));
  auto last_report = Clock::now();
  while (Clock::now() < until && !stopped_()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (Clock::now() - last_report > std::chrono::seconds(5)) {
      last_report = Clock::now();
      run_.event("recording", {{"observations", link->observations()}});
    }
  }
  link->set_recording(false);
  if (stopped_()) throw std::runtime_error("stopped");
  std::map<std::uint64_t, ObsRecord> obs;
  std::map<std::uint64_t, ActRecord> acts;
  link->take(obs, acts);
  const auto [rows, trajs] = write_transitions(plant_, obs, acts, {*exploration_version_}, path);
  const nlohmann::json recorded{{"observations", obs.size()}, {"actions", acts.size()}, {"rows", rows}, {"trajectories", trajs}};
  if (cfg_.data.aggregate_every > 0) {
    // Data aggregation records on through the search; what the exploration saw so
    // far bounds the states of later rows.
    all_obs_ = std::move(obs);
    all_acts_ = std::move(acts);
    exploration_box_.assign(plant_.observation_names().size(),
                            {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()});
    for (const auto& [seq, o] : all_obs_) {
      for (std::size_t j = 0; j < exploration_box_.size() && j < o.values.size(); ++j) {
        exploration_box_[j].first = std::min(exploration_box_[j].first, o.values[j]);
        exploration_box_[j].second = std::max(exploration_box_[j].second, o.values[j]);
      }
    }
    link->set_recording(true);
  }
  run_.say("trainer: recorded " + recorded["observations"].dump() + " observations, " + recorded["actions"].dump() +
           " actions -> " + std::to_string(rows) + " transitions in " + std::to_string(trajs) + " trajectories");
  run_.event("recorded", recorded);
  return recorded;
}

std::pair<std::size_t, std::size_t> Recording::aggregated(Deployment& deploy, const std::string& path) {
  std::map<std::uint64_t, ObsRecord> obs;
  std::map<std::uint64_t, ActRecord> acts;
  deploy.link()->take(obs, acts);
  all_obs_.merge(obs);
  all_acts_.merge(acts);
  std::set<std::uint64_t> versions{*exploration_version_};
  for (const auto& [version, origin] : deploy.lineage()) versions.insert(version);
  return write_transitions(plant_, all_obs_, all_acts_, versions, path, &exploration_box_);
}

}  // namespace fuzzyrl::trainer
