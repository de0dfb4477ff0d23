#pragma once
// Child processes of a command (the demo's controller, plant node and trainer; the
// soak bench's controller and plant node): started with fork/exec, their output in
// files, killed with the parent (PR_SET_PDEATHSIG), stopped with SIGTERM then SIGKILL.
//
// Thread contract: a Child is used from one thread.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fuzzyrl::cli {

struct Child {
  std::string name;
  pid_t pid = -1;
  int status = 0;
  bool exited = false;

  bool alive() {
    if (pid <= 0 || exited) return false;
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) {
      exited = true;
      status = st;
      return false;
    }
    return true;
  }
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0); }
  // SIGTERM, then SIGKILL after `grace_s`.
  void stop(double grace_s) {
    using Clock = std::chrono::steady_clock;
    if (!alive()) return;
    kill(pid, SIGTERM);
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(grace_s));
    while (alive() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (alive()) {
      kill(pid, SIGKILL);
      while (alive()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
};

// Starts argv[0] with `argv`, stdout to `out` and stderr to `err`; `who` prefixes the
// line on stderr that says so ("demo: started controller (pid 123): ...").
inline Child spawn(const std::string& who, const std::string& name, const std::vector<std::string>& argv,
                   const std::filesystem::path& out, const std::filesystem::path& err) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + name);
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    const int fo = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fo >= 0) dup2(fo, 1);
    if (fe >= 0) dup2(fe, 2);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, 0);
    // Signals the parent blocks or ignores must not stay blocked in the child.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  std::fprintf(stderr, "%s: started %s (pid %d): %s\n", who.c_str(), name.c_str(), pid, argv[0].c_str());
  return Child{name, pid};
}

}  // namespace fuzzyrl::cli
