#include "hil/verdict.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "plants/registry.hpp"

namespace fuzzyrl::hil {
namespace {

using nlohmann::json;

// Numbers for messages: whole (ms, us), 6 significant digits, shortest.
std::string whole(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}
std::string g6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A number from the report, or `fallback` when it is missing or null.
double number(const json& j, const char* key, double fallback = 0.0) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return fallback;
  return j[key].get<double>();
}

bool has_reaction(const json& report, const std::string& fault, const std::string& reaction) {
  if (!report.contains("reactions")) return false;
  for (const auto& r : report["reactions"]) {
    if (r.value("fault", std::string()) == fault && r.value("reaction", std::string()) == reaction) return true;
  }
  return false;
}

// nan / drop: HOLD when the window outlasts the watchdog clearly, recovery after it.
json sample_fault(const json& report, const Scenario& s, const VerdictOptions& o, const char* fault,
                  const char* recording_key, const FaultWindow& w) {
  const std::uint64_t from = w.from_step;
  const std::uint64_t until = std::min(w.until_step, s.steps);
  json f{{"fault", fault}};
  if (from >= until) {
    f["expected"] = "nothing (the window lies outside the episode)";
    f["handled"] = true;
    return f;
  }
  const double window_s = static_cast<double>(until - from) * o.plant_period_s;
  const double watchdog_s = static_cast<double>(s.watchdog_periods) / s.controller_rate_hz;
  const bool hold_expected = s.mode == Mode::kRealtime && w.rate >= 1.0 && window_s >= 2.0 * watchdog_s;
  const bool recovery_possible = until + 3 <= s.steps;
  std::uint64_t samples = 0;
  bool hold = false, recovered = false;
  for (const auto& rec : report.value("recordings", json::array())) {
    if (!rec.contains("sample_faults") || !rec["sample_faults"].contains(recording_key)) continue;
    const auto& r = rec["sample_faults"][recording_key];
    samples += r.value("samples", std::uint64_t{0});
    if (r.contains("hold_after_ms")) hold = true;
    if (r.contains("recovered_after_ms") && !r["recovered_after_ms"].is_null()) recovered = true;
  }
  f["samples"] = samples;
  f["hold_seen"] = hold;
  f["recovered"] = recovered;
  std::string expected = hold_expected ? "HOLD" : "HOLD optional";
  if (recovery_possible) expected += hold_expected ? ", then recovery" : ", recovery after a HOLD";
  f["expected"] = expected;
  std::string detail;
  bool handled = true;
  if (hold_expected && !hold) {
    handled = false;
    detail = "no HOLD, though the window (" + whole(window_s * 1e3) + " ms) is at least twice the watchdog (" +
             whole(watchdog_s * 1e3) + " ms)";
  } else if ((hold || hold_expected) && recovery_possible && !recovered) {
    handled = false;
    detail = "HOLD but no RUNNING action after the last faulted sample";
  }
  f["handled"] = handled;
  if (!detail.empty()) f["detail"] = detail;
  return f;
}

json faults_handled(const json& report, const Scenario& s, const VerdictOptions& o) {
  json out = json::array();
  if (s.faults.nan.rate > 0) out.push_back(sample_fault(report, s, o, "nan", "nan", s.faults.nan));
  if (s.faults.drop.rate > 0) out.push_back(sample_fault(report, s, o, "drop", "dropped", s.faults.drop));
  if (s.invalid_policy.enabled) {
    json f{{"fault", "invalid_policy"}, {"expected", "rejected, the active version kept"}};
    if (!report.contains("invalid_policy")) {
      f["handled"] = false;
      f["detail"] = "not injected: the run ended before at = " + shortest(s.invalid_policy.at_s) + " s";
    } else {
      const auto& ip = report["invalid_policy"];
      const bool rejected = ip.value("rejected", false), kept = ip.value("active_version_kept", false);
      f["handled"] = rejected && kept;
      if (!rejected)
        f["detail"] = "not rejected";
      else if (!kept)
        f["detail"] = "rejected, but the active version changed";
    }
    out.push_back(f);
  }
  auto restart = [&](const char* fault, const char* reaction, const char* what) {
    json f{{"fault", fault}, {"expected", what}};
    f["handled"] = has_reaction(report, fault, reaction);
    if (!f["handled"].get<bool>()) f["detail"] = std::string("no '") + reaction + "' reaction";
    out.push_back(f);
  };
  if (s.controller_restart.enabled) {
    restart("controller_restart", "policy_restored", "the restarted controller takes the policy up again");
  }
  if (s.plant_restart.enabled)
    restart("plant_restart", "observations_resumed", "the restarted plant node publishes again");
  if (s.shadow.enabled && report.contains("shadow")) {
    const auto& sh = report["shadow"];
    const bool never = sh.value("never_acted_in_shadow", true);
    json f{
        {"fault", "shadow"}, {"expected", "no action of the shadow version before its promotion"}, {"handled", never}};
    if (!never) f["detail"] = sh.value("plant_actions_of_shadow_version_before_promotion", json()).dump() + " actions";
    out.push_back(f);
  }
  return out;
}

json harness_verdict(const json& report, const Scenario& s, const VerdictOptions& o) {
  json reasons = json::array();
  json checks = json::object();

  const bool completed = report.value("ok", false);
  checks["completed"] = completed;
  if (!completed)
    reasons.push_back("the run did not complete: " + report.value("error", std::string("(no reason given)")));

  // Every episode ran all its steps (unless a duration bounds the run).
  std::uint64_t complete = 0;
  for (const auto& e : report.value("episodes", json::array())) {
    if (e.value("steps", std::uint64_t{0}) == s.steps) ++complete;
  }
  if (s.duration_s > 0) {
    checks["all_steps_ran"] = nullptr;
  } else {
    checks["all_steps_ran"] = complete >= s.episodes;
    if (complete < s.episodes) {
      reasons.push_back(std::to_string(complete) + " of " + std::to_string(s.episodes) + " episodes ran all " +
                        std::to_string(s.steps) + " steps");
    }
  }

  // Nothing lost: the plant's samples (the accounting) and the controller's actions.
  std::uint64_t lost = 0;
  const json accounting = report.value("accounting", json::array());
  for (const auto& a : accounting) lost += a.value("lost", std::uint64_t{0});
  std::uint64_t actions_dropped = 0;
  if (report.contains("controller") && report["controller"]["last_status"].is_object()) {
    actions_dropped = report["controller"]["last_status"].value("actions_dropped", std::uint64_t{0});
  }
  const bool nothing_lost = !accounting.empty() && lost == 0 && actions_dropped == 0;
  checks["nothing_lost"] = nothing_lost;
  if (accounting.empty()) reasons.push_back("no recording to account for the samples");
  if (lost > 0) reasons.push_back(std::to_string(lost) + " samples neither recorded nor counted dropped");
  if (actions_dropped > 0) reasons.push_back("the controller dropped " + std::to_string(actions_dropped) + " actions");

  const json faults = faults_handled(report, s, o);
  bool handled = true;
  for (const auto& f : faults) {
    if (f["handled"].get<bool>()) continue;
    handled = false;
    reasons.push_back("fault " + f["fault"].get<std::string>() + " not handled as expected (" +
                      f["expected"].get<std::string>() + "): " + f.value("detail", std::string()));
  }
  checks["faults_handled"] = handled;

  if (report.contains("lockstep_check")) {
    const bool identical = report["lockstep_check"].value("identical", false);
    checks["lockstep_identical"] = identical;
    if (!identical) {
      reasons.push_back("the lockstep run differs from the in-process rollout: " +
                        report["lockstep_check"].value("first_difference", std::string()));
    }
  } else {
    checks["lockstep_identical"] = nullptr;
  }

  return {{"pass", reasons.empty()},
          {"reasons", reasons},
          {"checks", checks},
          {"lost", lost},
          {"actions_dropped", actions_dropped},
          {"faults", faults}};
}

json control_verdict(const json& report, const Scenario& s, const VerdictOptions& o) {
  const bool has_goal = plants::plant_info(s.plant.name).has_goal;
  std::uint64_t n = 0, reached = 0, lockstep_n = 0, lockstep_reached = 0;
  json missed = json::array();
  for (const auto& e : report.value("episodes", json::array())) {
    ++n;
    if (e.value("success", false)) {
      ++reached;
    } else {
      missed.push_back(e.value("episode", json()));
    }
    if (e.contains("lockstep")) {
      ++lockstep_n;
      if (e["lockstep"].value("success", false)) ++lockstep_reached;
    }
  }
  json c{{"required", o.require_goal},
         {"episodes", n},
         {"return_mean", report.value("return_mean", json())},
         {"penalty_mean", report.value("penalty_mean", json())}};
  if (has_goal) {
    c["pass"] = n > 0 && reached == n;
    c["reached_goal"] = reached;
    c["success_rate"] = n > 0 ? json(static_cast<double>(reached) / static_cast<double>(n)) : json(nullptr);
    c["missed_goal"] = missed;
    c["rule"] = "cart-pole: the last quarter of the episode's steps inside the goal";
    if (lockstep_n > 0) c["lockstep_reached_goal"] = lockstep_reached;
  } else {
    c["pass"] = nullptr;
    c["reached_goal"] = nullptr;
    c["success_rate"] = nullptr;
    c["missed_goal"] = json::array();
    c["rule"] = "none: the " + s.plant.name + " plant has no goal; return_mean is its figure";
  }
  return c;
}

std::string us(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  return whole(j[key].get<double>());
}

}  // namespace

void add_verdicts(json& report, const Scenario& scenario, const VerdictOptions& options) {
  report["harness"] = harness_verdict(report, scenario, options);
  report["control"] = control_verdict(report, scenario, options);
  const bool harness = report["harness"]["pass"].get<bool>();
  const bool control = report["control"]["pass"].is_boolean() && report["control"]["pass"].get<bool>();
  const bool ok = harness && (!options.require_goal || control);
  report["ok"] = ok;
  // "error" keeps saying why a run is not ok.
  if (!ok && !report.contains("error")) {
    std::string why;
    for (const auto& r : report["harness"]["reasons"]) why += (why.empty() ? "" : "; ") + r.get<std::string>();
    if (harness) {
      const auto& c = report["control"];
      why = "the goal was required (--require-goal): " +
            (c["reached_goal"].is_null()
                 ? std::string("the plant has no goal")
                 : c["reached_goal"].dump() + " of " + c["episodes"].dump() + " episodes reached it");
    }
    report["error"] = why;
  }
}

std::string text_summary(const json& report) {
  std::ostringstream out;
  out << report.value("scenario", std::string("scenario")) << ": " << (report.value("ok", false) ? "ok" : "FAILED")
      << "\n";
  if (report.contains("error")) out << "error: " << report["error"].get<std::string>() << "\n";

  if (report.contains("harness")) {
    const auto& h = report["harness"];
    out << "harness: " << (h["pass"].get<bool>() ? "pass" : "FAIL");
    std::uint64_t obs = 0;
    for (const auto& a : report.value("accounting", json::array())) obs += a.value("recorded_obs", std::uint64_t{0});
    out << " (" << obs << " samples recorded, " << h["lost"].get<std::uint64_t>() << " lost";
    std::string faults;
    for (const auto& f : h["faults"]) {
      faults += (faults.empty() ? "" : ", ") + f["fault"].get<std::string>() +
                (f["handled"].get<bool>() ? " handled" : " NOT handled");
    }
    if (!faults.empty()) out << "; faults: " << faults;
    out << ")\n";
    for (const auto& r : h["reasons"]) out << "  harness: " << r.get<std::string>() << "\n";
  }
  if (report.contains("control")) {
    const auto& c = report["control"];
    out << "control: ";
    if (c["pass"].is_null()) {
      out << "n/a (" << c["rule"].get<std::string>() << "; return mean " << g6(number(c, "return_mean")) << ")";
    } else {
      out << (c["pass"].get<bool>() ? "pass" : "FAIL") << " (" << c["reached_goal"].get<std::uint64_t>() << " of "
          << c["episodes"].get<std::uint64_t>() << " episodes reached the goal";
      if (!c["missed_goal"].empty()) out << "; missed: episodes " << c["missed_goal"].dump();
      out << "; penalty mean " << g6(number(c, "penalty_mean")) << ")";
      if (!c["required"].get<bool>()) out << ", goal not required (--require-goal)";
    }
    out << "\n";
  }

  // Timing: the controller's figures (its last status sample) and the plant node's.
  const json last = report.contains("controller") ? report["controller"].value("last_status", json()) : json();
  out << "timing: controller ";
  if (last.is_object()) {
    const json late = last.value("lateness_us", json::object());
    out << "deadline misses " << last.value("deadline_misses", std::uint64_t{0}) << ", lateness p50/p99/max "
        << us(late, "p50") << "/" << us(late, "p99") << "/" << us(late, "max") << " us";
  } else {
    out << "no status";
  }
  out << "; plant ";
  const json plate = report.value("plant_lateness_us", json());
  if (report.value("mode", std::string()) == "lockstep") {
    out << "lockstep (no deadlines)";
  } else {
    out << "deadline misses " << report.value("plant_deadline_misses", json()).dump() << ", lateness p50/p99/max "
        << us(plate, "p50") << "/" << us(plate, "p99") << "/" << us(plate, "max") << " us";
  }
  out << ", stale steps " << report.value("stale_steps", json()).dump() << "\n";

  for (const auto& e : report.value("episodes", json::array())) {
    out << "episode " << e["episode"].dump() << ": return " << g6(number(e, "return")) << ", penalty "
        << e["penalty"].dump() << ", success " << e["success"].dump() << "\n";
  }
  if (report.contains("lockstep_check")) {
    out << "lockstep check: " << (report["lockstep_check"].value("identical", false) ? "identical" : "DIFFERENT")
        << "\n";
  }
  out << "report: " << report.value("run_dir", std::string()) << "/report.json\n";
  return out.str();
}

}  // namespace fuzzyrl::hil
