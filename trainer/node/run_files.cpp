#include "trainer/node/run_files.hpp"

#include <charconv>
#include <ctime>
#include <stdexcept>
#include <utility>

namespace fuzzyrl::trainer {

namespace fs = std::filesystem;

std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

RunFiles::RunFiles(const std::string& dir, Log log)
    : dir_(dir), log_(std::move(log)), t0_(std::chrono::steady_clock::now()) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "policies", ec);
  if (ec) throw std::runtime_error("run dir '" + dir + "': cannot create: " + ec.message());
  text_.open(fs::path(dir) / "trainer.log", std::ios::app);
  events_.open(fs::path(dir) / "events.jsonl", std::ios::trunc);
  if (!text_ || !events_) throw std::runtime_error("run dir '" + dir + "': cannot write trainer.log/events.jsonl");
}

double RunFiles::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void RunFiles::say(const std::string& line) {
  std::lock_guard lock(mutex_);
  text_ << utc_now() << " " << line << "\n" << std::flush;
  if (log_) log_(line);
}

void RunFiles::event(const std::string& name, nlohmann::json fields) {
  fields["t"] = elapsed();
  fields["event"] = name;
  std::lock_guard lock(mutex_);
  events_ << fields.dump() << "\n" << std::flush;
}

}  // namespace fuzzyrl::trainer
