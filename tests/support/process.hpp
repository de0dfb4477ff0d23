#pragma once
// Child processes for the tests that run the real programs (the `fuzzyrl` command line,
// fuzzyrl-controller): a shell command run to its end with its output captured, and a
// long-running child that the test waits for with a bound and kills at the end.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace fuzzyrl::test_support {

struct CommandResult {
  int exit_code = -1;  // the exit status, or -1 if the command did not exit (a signal)
  std::string out;     // stdout
  std::string err;     // stderr
};

// Runs `command` with /bin/sh -c (so it may set variables, redirect, chain) and waits for
// it; its stdout and stderr are captured whole through files in a private temporary
// folder (safe under ctest -j). stdin is inherited.
CommandResult run_command(const std::string& command);

// A child started from `args` (args[0] is the program's path, no shell), stdout
// inherited, stderr written to `stderr_file`. Killed (SIGKILL) and reaped in the
// destructor if it is still running, whatever the test did.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> args, std::filesystem::path stderr_file);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  void signal(int sig) const;
  // The exit code, or -1 if it did not exit within `timeout` (polled every 10 ms), or -2
  // if it died by a signal.
  int wait(std::chrono::milliseconds timeout);
  // What it has written to stderr so far.
  std::string stderr_text() const;

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::filesystem::path stderr_file_;
};

}  // namespace fuzzyrl::test_support
