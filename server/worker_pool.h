// A fixed set of worker threads behind a bounded FIFO queue: the planning
// pool of dpnav-server (and a second, small one for registrations and other
// map administration).
//
// Submit() never blocks: a full queue is refused at once (RESOURCE_EXHAUSTED)
// so an overloaded server answers quickly instead of queueing without bound.
// A job whose deadline passes while it waits is not run: its `expired`
// callback answers it instead. Shutdown() stops accepting, lets the workers
// finish every queued job (each is run or expired, so every RPC is answered),
// and joins them.
//
// Thread-safe.
#ifndef DPNAV_SERVER_WORKER_POOL_H_
#define DPNAV_SERVER_WORKER_POOL_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace dpnav::server {

class WorkerPool {
 public:
  struct Job {
    absl::Time deadline = absl::InfiniteFuture();
    std::function<void()> run;      // Runs on a worker.
    std::function<void()> expired;  // Runs on a worker instead of `run` when late.
  };
  struct Stats {
    size_t queued = 0;
    size_t capacity = 0;
    int workers = 0;
    int busy = 0;
    uint64_t accepted = 0;
    uint64_t rejected = 0;  // Queue full.
    uint64_t expired = 0;   // Deadline passed while queued.
  };

  // `workers` >= 1 threads named `name`; at most `capacity` jobs waiting for
  // a worker (beyond those an idle worker is about to take).
  WorkerPool(std::string name, int workers, size_t capacity);
  ~WorkerPool();  // Shutdown().
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // RESOURCE_EXHAUSTED when the queue is full, UNAVAILABLE after Shutdown().
  // On error the job is dropped without running either callback.
  absl::Status Submit(Job job);

  // Stops accepting, drains the queue, joins the workers. Idempotent.
  void Shutdown();

  Stats GetStats() const;

 private:
  void WorkerLoop();

  const std::string name_;
  const size_t capacity_;
  std::vector<std::thread> threads_;
  std::atomic<int> busy_{0};  // Written under mu_; read lock-free for stats.
  std::atomic<uint64_t> accepted_{0};
  std::atomic<uint64_t> rejected_{0};
  std::atomic<uint64_t> expired_{0};

  mutable absl::Mutex mu_;
  std::deque<Job> queue_ ABSL_GUARDED_BY(mu_);
  bool closed_ ABSL_GUARDED_BY(mu_) = false;
  absl::Mutex join_mu_;  // Serializes Shutdown() callers.
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_WORKER_POOL_H_
