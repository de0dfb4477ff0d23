#include "trainer/node/deployment.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "idl/dds_endpoints.hpp"
#include "idl/policy_msg.hpp"
#include "idl/topics.hpp"
#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::trainer {

namespace fs = std::filesystem;

Deployment::Deployment(const TrainerNodeConfig& config, const policy::PlantSpec& spec, RunFiles& run,
                       std::function<bool()> stopped)
    : cfg_(config), spec_(spec), run_(run), stopped_(std::move(stopped)) {}

void Deployment::discover() {
  if (!cfg_.dds.publish) return;
  run_.event("phase", {{"phase", "discovery"}});
  link_ = std::make_unique<LiveLink>(cfg_.dds.domain, cfg_.plant, stopped_);
  if (!link_->wait_controller(cfg_.dds.discovery_timeout_s)) {
    if (stopped_()) throw std::runtime_error("stopped");
    throw std::runtime_error("no controller appeared on domain " + std::to_string(cfg_.dds.domain) + " within " +
                             num(cfg_.dds.discovery_timeout_s) + " s (topic '" + dds::kPolicyTopic +
                             "' has no reader or '" + dds::kControllerStatusTopic + "' no writer)");
  }
  link_->wait_first_status(5.0);
  // Versions must increase: start above whatever is live or was last published.
  const auto s = link_->status();
  if (s) next_version_ = std::max(next_version_, s->active_version() + 1);
  if (s) next_version_ = std::max(next_version_, s->last_rejected_version() + 1);
  if (const auto lp = link_->latest_policy()) {
    next_version_ = std::max(next_version_, lp->version() + 1);
    if (s && lp->version() == s->active_version()) {
      try {
        active_ = dds::from_msg(*lp);
        policy::validate(*active_, spec_);
      } catch (const std::exception&) {
        active_.reset();
      }
    }
  }
  run_.say("trainer: controller found (active version " + (s ? std::to_string(s->active_version()) : std::string("?")) +
           "), next version " + std::to_string(next_version_));
}

std::string Deployment::publish(policy::Policy p, nlohmann::json prov) {
  p.version = next_version_++;
  policy_of_[p.version] = p;
  lineage_[p.version] = p.version;
  if (prov.contains("model_fitness")) model_fitness_of_[p.version] = prov["model_fitness"].get<double>();
  if (prov.value("method", "") == "exploration") exploration_.insert(p.version);
  prov["version"] = p.version;
  prov["published_utc"] = utc_now();
  // The message carries a compact provenance (the IDL bounds it to 1024 characters).
  nlohmann::json compact{{"method", prov.value("method", "")},
                         {"seed", prov.value("seed", 0)},
                         {"model_fitness", prov.value("model_fitness", 0.0)},
                         {"evaluations", prov.value("evaluations", 0)},
                         {"complexity", policy::complexity(p)},
                         {"data", fs::path(prov.value("data", "")).filename().string()},
                         {"model", fs::path(prov.value("model", "")).filename().string()}};
  if (prov.contains("model_states")) compact["model_states"] = prov["model_states"];
  p.provenance_json = compact.dump();
  std::string outcome = "offline";
  if (link_) {
    // Shadow first, when there is an active policy to run beside (the exploration
    // policy is the first to act and has nothing to be compared with).
    const auto status = link_->status();
    const bool via_shadow =
        cfg_.deploy.shadow_first && prov.value("method", "") != "exploration" && status && status->active_version() != 0;
    bool promote = true;
    if (via_shadow) {
      run_.event("shadow", {{"version", p.version}, {"min_cycles", cfg_.deploy.shadow.min_cycles}});
      const dds::ShadowGate gate = link_->run_shadow(p, cfg_.deploy.shadow);
      prov["shadow"] = shadow_report(gate);
      run_.event("shadow_verdict", {{"version", p.version}, {"shadow", prov["shadow"]}});
      run_.say("trainer: version " + std::to_string(p.version) + " in shadow: " + gate.reason());
      promote = gate.verdict() == dds::ShadowGate::Verdict::kPassed;
      if (!promote) outcome = "shadow failed: " + gate.reason();
    }
    if (promote) {
      link_->publish(p);
      run_.event("published", {{"version", p.version},
                               {"model_fitness", prov.value("model_fitness", 0.0)},
                               {"method", prov.value("method", "")}});
      outcome = link_->confirm(p.version, cfg_.dds.confirm_timeout_s);
    }
  }
  prov["outcome"] = outcome;
  const std::string base = "policies/v" + std::to_string(p.version);
  policy::write_policy_file(p, run_.path(base + ".json").string());
  std::ofstream(run_.path(base + ".provenance.json")) << prov.dump(2) << "\n";
  nlohmann::json entry{{"version", p.version},
                       {"outcome", outcome},
                       {"policy", base + ".json"},
                       {"method", prov.value("method", "")},
                       {"complexity", policy::complexity(p)}};
  if (prov.contains("model_fitness")) entry["model_fitness"] = prov["model_fitness"];
  if (prov.contains("model_states")) entry["model_states"] = prov["model_states"];
  if (prov.contains("evaluations")) entry["evaluations"] = prov["evaluations"];
  if (prov.contains("shadow")) entry["shadow"] = prov["shadow"];
  published_.push_back(entry);
  run_.event(outcome == "live" ? "live" : "not_live", {{"version", p.version}, {"outcome", outcome}});
  run_.say("trainer: version " + std::to_string(p.version) + " (" + prov.value("method", "") + "): " + outcome);
  if (outcome == "live") active_ = p;
  return outcome;
}

std::uint64_t Deployment::origin_of(std::uint64_t version) const {
  const auto it = lineage_.find(version);
  return it == lineage_.end() ? version : it->second;
}

std::map<std::uint64_t, LiveTracker::Stats> Deployment::live_by_policy() {
  if (!link_) return {};
  std::map<std::uint64_t, LiveTracker::Stats> by;
  std::map<std::uint64_t, double> sums;
  for (const auto& [version, st] : link_->live_stats()) {
    const auto it = lineage_.find(version);
    if (it == lineage_.end()) continue;  // not ours (before the node started, or HOLD's 0)
    by[it->second].episodes += st.episodes;
    sums[it->second] += st.mean_penalty * st.episodes;
  }
  for (auto& [origin, st] : by) st.mean_penalty = sums[origin] / st.episodes;
  return by;
}

std::optional<LiveTracker::Stats> Deployment::active_live() {
  if (!link_ || !active_ || is_exploration(active_->version)) return std::nullopt;
  const auto by = link_->live_stats();
  const auto it = by.find(active_->version);
  return it == by.end() ? LiveTracker::Stats{} : it->second;
}

bool Deployment::await_live_episodes() {
  if (!link_ || cfg_.live.episodes <= 0 || !active_ || stopped_()) return false;
  const std::uint64_t watched = origin_of(active_->version);
  if (exploration_.count(watched)) return false;
  int episodes = 0;
  const bool done = dds::wait_for(
      [&] {
        if (stopped_()) return true;
        const auto by = live_by_policy();
        const auto it = by.find(watched);
        episodes = it == by.end() ? 0 : it->second.episodes;
        return episodes >= cfg_.live.episodes;
      },
      std::chrono::duration<double>(cfg_.live.wait_s));
  if (!done) {
    // Live selection cannot judge this version; say why it might be (no observations
    // from the plant reach the trainer, or its episodes are cut short or mixed).
    run_.say("trainer: v" + std::to_string(active_->version) + " ran " + std::to_string(episodes) + " of " +
             std::to_string(cfg_.live.episodes) + " complete live episodes within " + num(cfg_.live.wait_s) +
             " s (observations received so far: " + std::to_string(link_->observations_received()) + ")");
    run_.event("live_wait_timeout", {{"version", active_->version},
                                     {"episodes", episodes},
                                     {"observations_received", link_->observations_received()}});
  }
  return done;
}

void Deployment::maybe_reinstate(const nlohmann::json& context) {
  if (!link_ || cfg_.live.episodes <= 0 || !active_ || stopped_()) return;
  const auto by = live_by_policy();
  const std::uint64_t current = origin_of(active_->version);
  const auto cur = by.find(current);
  if (cur == by.end() || cur->second.episodes < cfg_.live.episodes) return;
  std::optional<std::uint64_t> best_live;
  for (const auto& [origin, st] : by) {
    if (exploration_.count(origin) || st.episodes < cfg_.live.episodes) continue;
    if (!best_live || st.mean_penalty < by.at(*best_live).mean_penalty) best_live = origin;
  }
  if (!best_live || *best_live == current) return;
  const auto& winner = by.at(*best_live);
  if (!(cur->second.mean_penalty > winner.mean_penalty * (1.0 + cfg_.live.margin))) return;
  run_.say("trainer: v" + std::to_string(active_->version) + " runs worse live (mean penalty " +
           num(cur->second.mean_penalty) + " over " + std::to_string(cur->second.episodes) + " episodes) than v" +
           std::to_string(*best_live) + " (" + num(winner.mean_penalty) + " over " + std::to_string(winner.episodes) +
           "): reinstating v" + std::to_string(*best_live));
  nlohmann::json prov{{"method", "reinstated"},
                      {"seed", cfg_.seed},
                      {"reinstates", *best_live},
                      {"replaces", active_->version},
                      {"live_penalty", winner.mean_penalty},
                      {"live_episodes", winner.episodes},
                      {"replaced_live_penalty", cur->second.mean_penalty},
                      {"replaced_live_episodes", cur->second.episodes}};
  prov.update(context);
  if (model_fitness_of_.count(*best_live)) prov["model_fitness"] = model_fitness_of_[*best_live];
  const std::uint64_t version = next_version_;
  const std::string outcome = publish(policy_of_.at(*best_live), prov);
  lineage_[version] = *best_live;
  reinstated_.push_back({{"version", version},
                         {"reinstates", *best_live},
                         {"replaces", prov["replaces"]},
                         {"live_penalty", winner.mean_penalty},
                         {"replaced_live_penalty", cur->second.mean_penalty},
                         {"outcome", outcome}});
  run_.event("reinstated", reinstated_.back());
}

}  // namespace fuzzyrl::trainer
