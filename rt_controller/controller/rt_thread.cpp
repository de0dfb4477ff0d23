#include "rt_controller/controller/rt_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>

namespace fuzzyrl::controller {
namespace {

std::string refused(const std::string& what, int err) {
  return what + ": refused (" + std::strerror(err) + "), running without it";
}

}  // namespace

SettingsReport apply_thread_settings(const ThreadSettings& s) {
  SettingsReport r;
  if (s.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
      r.lines.push_back("mlockall: memory locked (current and future pages)");
    } else {
      r.lines.push_back(refused("mlockall", errno));
    }
  } else {
    r.lines.push_back("mlockall: off by configuration");
  }

  if (s.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = s.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0) {
      r.fifo = true;
      r.lines.push_back("SCHED_FIFO: priority " + std::to_string(s.fifo_priority));
    } else {
      r.lines.push_back(refused("SCHED_FIFO priority " + std::to_string(s.fifo_priority), err));
    }
  } else {
    r.lines.push_back("SCHED_FIFO: off by configuration (normal scheduling)");
  }

  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err == 0) {
      r.pinned = true;
      r.lines.push_back("CPU affinity: pinned to CPU " + std::to_string(s.cpu));
    } else {
      r.lines.push_back(refused("CPU affinity to CPU " + std::to_string(s.cpu), err));
    }
  } else {
    r.lines.push_back("CPU affinity: off by configuration");
  }

  if (s.fine_timer_slack) {
    if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0) {
      r.fine_slack = true;
      r.lines.push_back("timer slack: 1 ns");
    } else {
      r.lines.push_back(refused("timer slack 1 ns", errno));
    }
  }
  return r;
}

}  // namespace fuzzyrl::controller
