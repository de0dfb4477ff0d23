#pragma once
// A small fixed-size thread pool for the fitness engine: run(n, fn) calls
// fn(task, worker) for every task in [0, n) on the pool's threads plus the caller,
// and returns when all are done. Tasks are handed out by an atomic counter; which
// worker runs which task is not deterministic, so callers make each task's result
// depend on the task index only (the fitness engine's results do not depend on
// the number of threads).
//
// Thread contract: run() may be called from one thread at a time (the owner). Workers
// sleep on a condition variable between runs. The first exception a task throws is
// rethrown by run() after every task has finished or been skipped.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fuzzyrl::trainer {

class ThreadPool {
 public:
  // `threads` in total, the calling thread included (>= 1).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void run(std::size_t tasks, const std::function<void(std::size_t task, int worker)>& fn);

 private:
  void worker_loop(int worker);
  void drain(int worker);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(std::size_t, int)>* fn_ = nullptr;
  std::size_t tasks_ = 0;
  std::atomic<std::size_t> next_{0};
  std::uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace fuzzyrl::trainer
