#include "server/worker_pool.h"

#include <pthread.h>

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace dpnav::server {

WorkerPool::WorkerPool(std::string name, int workers, size_t capacity)
    : name_(std::move(name)), capacity_(capacity) {
  workers = std::max(workers, 1);
  threads_.reserve(workers);
  for (int k = 0; k < workers; ++k) {
    threads_.emplace_back([this] { WorkerLoop(); });
    // Thread names show in top/gdb; Linux limits them to 15 characters.
    const std::string tname = absl::StrCat(name_.substr(0, 10), "-", k).substr(0, 15);
    pthread_setname_np(threads_.back().native_handle(), tname.c_str());
  }
}

WorkerPool::~WorkerPool() { Shutdown(); }

absl::Status WorkerPool::Submit(Job job) {
  absl::MutexLock lock(&mu_);
  if (closed_) return absl::UnavailableError("the server is shutting down");
  // Idle workers take jobs at once, so they do not count against the queue.
  const size_t idle = threads_.size() - static_cast<size_t>(busy_.load());
  if (queue_.size() >= capacity_ + idle) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return absl::ResourceExhaustedError(
        absl::StrCat("the ", name_, " queue is full (", capacity_, " waiting); retry later"));
  }
  queue_.push_back(std::move(job));
  accepted_.fetch_add(1, std::memory_order_relaxed);
  return absl::OkStatus();
}

void WorkerPool::WorkerLoop() {
  for (;;) {
    Job job;
    {
      absl::MutexLock lock(&mu_);
      mu_.Await(absl::Condition(
          +[](WorkerPool* p)
               ABSL_EXCLUSIVE_LOCKS_REQUIRED(p->mu_) { return p->closed_ || !p->queue_.empty(); },
          this));
      if (queue_.empty()) return;  // Closed and drained.
      job = std::move(queue_.front());
      queue_.pop_front();
      busy_.fetch_add(1, std::memory_order_relaxed);
    }
    if (absl::Now() >= job.deadline) {
      expired_.fetch_add(1, std::memory_order_relaxed);
      if (job.expired) job.expired();
    } else if (job.run) {
      job.run();
    }
    absl::MutexLock lock(&mu_);
    busy_.fetch_sub(1, std::memory_order_relaxed);
  }
}

void WorkerPool::Shutdown() {
  absl::MutexLock join_lock(&join_mu_);
  {
    absl::MutexLock lock(&mu_);
    closed_ = true;
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

WorkerPool::Stats WorkerPool::GetStats() const {
  Stats s;
  {
    absl::MutexLock lock(&mu_);
    s.queued = queue_.size();
  }
  s.capacity = capacity_;
  s.workers = static_cast<int>(threads_.size());
  s.busy = busy_.load(std::memory_order_relaxed);
  s.accepted = accepted_.load(std::memory_order_relaxed);
  s.rejected = rejected_.load(std::memory_order_relaxed);
  s.expired = expired_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace dpnav::server
