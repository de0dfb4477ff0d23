#include "tests/support/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <system_error>
#include <thread>
#include <utility>

#include "tests/support/temp_dir.hpp"

extern char** environ;

namespace fuzzyrl::test_support {
namespace {

// Spawns argv with stdout/stderr opened onto the given files ("" keeps the parent's).
pid_t spawn(std::vector<std::string>& args, const std::string& stdout_file, const std::string& stderr_file) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!stdout_file.empty())
    posix_spawn_file_actions_addopen(&fa, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!stderr_file.empty())
    posix_spawn_file_actions_addopen(&fa, 2, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

}  // namespace

CommandResult run_command(const std::string& command) {
  // A folder of this call's own (mkdtemp), so that threads and processes never share one.
  std::string scratch = (std::filesystem::temp_directory_path() / "fuzzyrl_command_XXXXXX").string();
  CommandResult r;
  if (::mkdtemp(scratch.data()) == nullptr) return r;
  const std::string out = scratch + "/stdout.txt";
  const std::string err = scratch + "/stderr.txt";
  std::vector<std::string> args{"/bin/sh", "-c", command};
  const pid_t pid = spawn(args, out, err);
  int status = 0;
  bool waited = pid > 0;
  while (waited && waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) waited = false;
  }
  if (waited) {
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(out);
    r.err = read_file(err);
  }
  std::error_code ec;
  std::filesystem::remove_all(scratch, ec);
  return r;
}

ChildProcess::ChildProcess(std::vector<std::string> args, std::filesystem::path stderr_file)
    : stderr_file_(std::move(stderr_file)) {
  pid_ = spawn(args, "", stderr_file_.string());
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

void ChildProcess::signal(int sig) const {
  kill(pid_, sig);
}

int ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

std::string ChildProcess::stderr_text() const {
  return read_file(stderr_file_);
}

}  // namespace fuzzyrl::test_support
