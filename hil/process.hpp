#pragma once
// Child processes of the scenario runner: started with stdout/stderr redirected to
// files, stopped with a bounded SIGTERM-then-SIGKILL, and killed by the kernel if the
// runner itself dies (PR_SET_PDEATHSIG), so no process outlives its run or test.
//
// Thread contract: a ChildProcess is used from one thread. start() forks; the child
// only calls async-signal-safe functions before exec.
#include <sys/types.h>

#include <csignal>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace fuzzyrl::hil {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  // kills a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;

  // argv[0] is the executable path. Throws std::runtime_error naming it when it
  // cannot be started (missing file, fork failure). The kernel sends the child
  // `parent_death_signal` if this process dies: SIGKILL for the harness, whose
  // faults kill children anyway; SIGTERM where a child should still write its files
  // (the demo).
  void start(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path,
             int parent_death_signal = SIGKILL);

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // Non-blocking: true while the child has not exited.
  bool running();
  // Waits up to `timeout` for the exit; the exit code (128 + signal if killed).
  std::optional<int> wait_for(std::chrono::duration<double> timeout);
  // SIGTERM, then SIGKILL after `grace`; returns the exit code.
  int stop(std::chrono::duration<double> grace = std::chrono::seconds(3));
  // SIGKILL now (a crash fault); returns the exit code.
  int kill_now();
  std::optional<int> exit_code() const { return exit_code_; }
  // CLOCK_MONOTONIC ns just before the fork.
  std::int64_t start_ns() const { return start_ns_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::int64_t start_ns_ = 0;
};

// Absolute path of this executable (/proc/self/exe) and its folder.
std::string self_executable();
// The fuzzyrl-controller binary next to this executable; throws std::runtime_error
// saying where it looked when it is missing.
std::string controller_executable();

}  // namespace fuzzyrl::hil
