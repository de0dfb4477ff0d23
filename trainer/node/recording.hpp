#pragma once
// The trainer node's data phase as a unit with its own state (trainer_node.hpp, step
// 1): the exploration policy published, the live topics recorded for
// data.record_seconds, the transitions written as the run's data set. With data
// aggregation (data.aggregate_every > 0) the recording goes on through the search, and
// aggregated() writes everything recorded so far under the exploration and every
// searched version, inside the observation box the exploration covered (the model is
// not trusted beyond the states it was trained on).
//
// Thread contract: the node's thread only (the samples arrive on LiveLink's DDS
// threads under its mutex). Allocates; throws std::runtime_error for a stop request
// ("stopped") or an exploration the controller did not run.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "plants/plant.hpp"
#include "trainer/node/deployment.hpp"
#include "trainer/node/live_link.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::trainer {

class Recording {
 public:
  Recording(const TrainerNodeConfig& config, const plants::Plant& plant, RunFiles& run, std::function<bool()> stopped);

  // Publishes the exploration policy (it must go live), records for
  // data.record_seconds and writes the transitions to `path` (the format of `fuzzyrl
  // dataset`). Returns the summary's "recorded" object.
  nlohmann::json record(Deployment& deploy, const std::string& path);

  // The exploration's version, once it went live.
  const std::optional<std::uint64_t>& exploration_version() const { return exploration_version_; }

  // Data aggregation: the recording so far (the exploration and every version `deploy`
  // published) written to `path`; returns its rows and trajectories.
  std::pair<std::size_t, std::size_t> aggregated(Deployment& deploy, const std::string& path);

 private:
  const TrainerNodeConfig& cfg_;
  const plants::Plant& plant_;
  RunFiles& run_;
  std::function<bool()> stopped_;
  std::optional<std::uint64_t> exploration_version_;
  std::map<std::uint64_t, ObsRecord> all_obs_;  // data aggregation: everything recorded
  std::map<std::uint64_t, ActRecord> all_acts_;
  ObservationBox exploration_box_;  // what the exploration saw: bounds the aggregated rows
};

}  // namespace fuzzyrl::trainer
