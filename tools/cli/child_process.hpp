#pragma once
// Child processes of a command (the demo's controller, plant node and trainer; the
// soak bench's controller and plant node): the harness' ChildProcess (hil/process.hpp:
// fork/exec, output in files, a bounded SIGTERM-then-SIGKILL stop) with a name and a
// line on stderr when each starts. They get SIGTERM if the command dies, so that they
// still write their files.
//
// Thread contract: a Child is used from one thread.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hil/process.hpp"

namespace fuzzyrl::cli {

struct Child {
  std::string name;
  hil::ChildProcess process;

  bool alive() { return process.running(); }
  // The exit code once it has exited (128 + signal if killed), else -1.
  int exit_code() const { return process.exit_code().value_or(-1); }
  pid_t pid() const { return process.pid(); }
  // SIGTERM, then SIGKILL after `grace_s`.
  void stop(double grace_s) { process.stop(std::chrono::duration<double>(grace_s)); }
};

// Starts argv[0] with `argv`, stdout to `out` and stderr to `err`; `who` prefixes the
// line on stderr that says so ("demo: started controller (pid 123): ...").
inline Child spawn(const std::string& who, const std::string& name, const std::vector<std::string>& argv,
                   const std::filesystem::path& out, const std::filesystem::path& err) {
  Child child{name, {}};
  child.process.start(argv, out.string(), err.string(), SIGTERM);
  std::fprintf(stderr, "%s: started %s (pid %d): %s\n", who.c_str(), name.c_str(), child.pid(), argv[0].c_str());
  return child;
}

}  // namespace fuzzyrl::cli
