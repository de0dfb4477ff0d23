#include "trainer/node/policy_publisher.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "idl/topics.hpp"
#include "idl/policy_msg.hpp"

namespace fuzzyrl::trainer {
namespace {

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", s);
  return buffer;
}

}  // namespace

PolicyPublisher::PolicyPublisher(dds::DdsNode& node, const std::string& plant, std::function<bool()> stopped)
    : stopped_(std::move(stopped)) {
  writer_ = &node.make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
  shadow_writer_ = &node.make_writer<msg::Policy>(dds::kPolicyTopic, dds::qos::kPolicyWriter);
  status_reader_ = &node.make_reader<msg::ControllerStatus>(
      dds::kControllerStatusTopic, dds::qos::kStatusReader,
      [latest = latest_, plant](const msg::ControllerStatus& s) {
        if (s.plant() != plant) return;
        std::lock_guard lock(latest->mutex);
        latest->status = s;
        latest->have = true;
      });
}

bool PolicyPublisher::wait_controller(double timeout_s) {
  const auto stop = [&] { return stopped_ && stopped_(); };
  return dds::wait_for([&] {
                    return stop() ||
                           (writer_->matched() > 0 && shadow_writer_->matched() > 0 && status_reader_->matched() > 0);
                  },
                  std::chrono::duration<double>(timeout_s)) &&
         !stop();
}

bool PolicyPublisher::wait_first_status(double timeout_s) {
  const auto stop = [&] { return stopped_ && stopped_(); };
  return dds::wait_for([&] { return stop() || status().has_value(); }, std::chrono::duration<double>(timeout_s)) && !stop();
}

std::optional<msg::ControllerStatus> PolicyPublisher::status() const {
  std::lock_guard lock(latest_->mutex);
  if (!latest_->have) return std::nullopt;
  return latest_->status;
}

void PolicyPublisher::publish(const policy::Policy& p, bool shadow) {
  msg::Policy m = dds::to_msg(p);
  m.shadow(shadow);
  if (!(shadow ? shadow_writer_ : writer_)->write(m)) throw std::runtime_error("DDS write of policy version " + std::to_string(p.version) + " failed");
}

template <typename Done>
std::string PolicyPublisher::settle(std::uint64_t version, double timeout_s, const char* where, Done done) {
  std::string outcome;
  const bool ok = dds::wait_for(
      [&] {
        if (stopped_ && stopped_()) return true;
        const auto s = status();
        if (!s) return false;
        if (done(*s)) {
          outcome = "live";
          return true;
        }
        if (s->last_rejected_version() == version) {
          outcome = "rejected: " + std::string(s->last_rejection_reason());
          return true;
        }
        return false;
      },
      std::chrono::duration<double>(timeout_s));
  if (!ok || outcome.empty()) {
    const auto s = status();
    outcome = "unconfirmed: the controller status did not report version " + std::to_string(version) + " " + where +
              " within " + seconds_text(timeout_s) + " s (active " +
              (s ? std::to_string(s->active_version()) : std::string("none")) + ")";
  }
  return outcome;
}

std::string PolicyPublisher::confirm(std::uint64_t version, double timeout_s) {
  return settle(version, timeout_s, "as active", [&](const msg::ControllerStatus& s) { return s.active_version() == version; });
}

std::string PolicyPublisher::confirm_shadow(std::uint64_t version, double timeout_s) {
  const std::string r = settle(version, timeout_s, "in the shadow slot",
                               [&](const msg::ControllerStatus& s) { return s.shadow_version() == version; });
  return r == "live" ? "shadow" : r;
}

dds::ShadowGate PolicyPublisher::run_shadow(const policy::Policy& p, const dds::ShadowCriteria& criteria) {
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const policy::PlantSpec* spec = policy::find_plant_spec(p.plant);
  if (spec == nullptr) throw std::invalid_argument("policy version " + std::to_string(p.version) + ": unknown plant '" + p.plant + "'");
  dds::ShadowGate gate(p.version, *spec, criteria, 0.0);
  publish(p, /*shadow=*/true);
  while (!(stopped_ && stopped_()) && gate.verdict() == dds::ShadowGate::Verdict::kWaiting) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (const auto s = status()) {
      gate.observe(*s, seconds());
    } else {
      gate.tick(seconds());
    }
  }
  return gate;
}

nlohmann::json shadow_report(const dds::ShadowGate& gate) {
  const dds::ShadowFigures& f = gate.figures();
  return {{"verdict", dds::verdict_name(gate.verdict())}, {"reason", gate.reason()},
          {"cycles", f.cycles}, {"seconds", f.seconds}, {"nonfinite", f.nonfinite},
          {"diff_mean", f.diff_mean}, {"diff_p99", f.diff_p99}, {"diff_max", f.diff_max},
          {"limit_share", f.limit_share}, {"exec_p99_us", f.exec_p99_us}, {"action_range_width", gate.width()}};
}

}  // namespace fuzzyrl::trainer
