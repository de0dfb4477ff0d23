#pragma once
// Deployment: the trainer node's side of the controller, as one unit with its own
// state: finding the controller (discovery), publishing a policy (shadow first, the
// controller's verdict, the policy and its provenance in the run folder) and live
// selection over what the versions ran live.
//
// Versions: the first is above whatever the controller runs or last rejected; each
// publish takes the next. A version's "origin" is the version whose policy it runs (a
// reinstated version runs an earlier one's); live figures are kept per origin.
//
// Live selection (TrainerNodeConfig::live.episodes > 0): await_live_episodes() waits
// (at most live.wait_s) until the active version has run its live episodes;
// maybe_reinstate() publishes the best earlier version again when the active one runs
// worse by more than live_margin. Both do nothing offline, without a version, or for
// the exploration policy.
//
// Thread contract: the node's thread only; not real-time safe.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "rt_controller/policy/policy.hpp"
#include "trainer/node/live_link.hpp"
#include "trainer/node/run_files.hpp"
#include "trainer/node/trainer_node.hpp"

namespace fuzzyrl::trainer {

class Deployment {
 public:
  // Offline (config.dds.publish false): publishing only writes the files, outcome "offline".
  Deployment(const TrainerNodeConfig& config, const policy::PlantSpec& spec, RunFiles& run,
             std::function<bool()> stopped);

  // Discovery: waits for the controller (config.dds.discovery_timeout_s) and learns what
  // it runs. Throws std::runtime_error naming the domain and topics when none appears,
  // "stopped" on a stop request. Offline: nothing.
  void discover();

  // Publishes p under the next version with provenance `prov` (its "method" decides
  // exploration / shadow), waits for the controller's verdict and writes
  // policies/v<N>.json and .provenance.json. Returns "live", "offline", "rejected: ...",
  // "unconfirmed: ..." or "shadow failed: ...".
  std::string publish(policy::Policy p, nlohmann::json prov);

  // What the controller runs, if known (a policy this run published live, or the one
  // found at discovery).
  const std::optional<policy::Policy>& active() const { return active_; }
  std::uint64_t next_version() const { return next_version_; }
  LiveLink* link() { return link_.get(); }
  bool online() const { return link_ != nullptr; }

  bool is_exploration(std::uint64_t version) const { return exploration_.count(origin_of(version)) > 0; }
  std::uint64_t origin_of(std::uint64_t version) const;
  // Every version this run published, with its origin.
  const std::map<std::uint64_t, std::uint64_t>& lineage() const { return lineage_; }

  // The live figures per origin (a reinstated version counts under the one it runs).
  std::map<std::uint64_t, LiveTracker::Stats> live_by_policy();
  // The active version's live figures; nullopt offline, without one, or for the
  // exploration policy.
  std::optional<LiveTracker::Stats> active_live();

  // Live selection (see above). `context` goes into a reinstated version's provenance
  // (evaluations, data, model).
  bool await_live_episodes();
  void maybe_reinstate(const nlohmann::json& context);

  // The summary's "published" and "reinstated" arrays.
  const nlohmann::json& published() const { return published_; }
  const nlohmann::json& reinstated() const { return reinstated_; }

 private:
  const TrainerNodeConfig& cfg_;
  const policy::PlantSpec& spec_;
  RunFiles& run_;
  std::function<bool()> stopped_;
  std::unique_ptr<LiveLink> link_;
  std::uint64_t next_version_ = 1;
  std::optional<policy::Policy> active_;
  // Live selection's memory: every published version's policy and model fitness, and
  // which version's policy it runs.
  std::map<std::uint64_t, policy::Policy> policy_of_;
  std::map<std::uint64_t, std::uint64_t> lineage_;
  std::map<std::uint64_t, double> model_fitness_of_;
  std::set<std::uint64_t> exploration_;
  nlohmann::json published_ = nlohmann::json::array();
  nlohmann::json reinstated_ = nlohmann::json::array();
};

}  // namespace fuzzyrl::trainer
