#include "ltp/daemon/file_worker.hpp"

#include <chrono>

#include <sys/resource.h>
#include <unistd.h>

namespace ltp::daemon {

FileWorker::FileWorker(int nice_increment)
    : thread_([this, nice_increment] { loop(nice_increment); }) {}

FileWorker::~FileWorker() {
  stop();
}

std::unique_ptr<WorkerJob> FileWorker::submit(std::unique_ptr<WorkerJob> job) {
  if (stopped_ || in_flight_ >= kMaxJobs) return job;
  // Cannot fail: at most kMaxJobs are in flight, so neither queue can be full.
  if (!todo_.push(std::move(job))) return job;
  ++in_flight_;
  todo_ready_.release();
  return nullptr;
}

std::unique_ptr<WorkerJob> FileWorker::take_done() {
  std::unique_ptr<WorkerJob> job;
  if (!done_.pop(job)) return nullptr;
  --in_flight_;
  return job;
}

bool FileWorker::wait_done(int timeout_ms) {
  // A release may be left over from a job take_done() already took: then this returns at once
  // and the caller finds nothing, and waits again.
  return done_ready_.try_acquire_for(std::chrono::milliseconds(timeout_ms));
}

void FileWorker::stop() {
  if (stopped_) return;
  stopped_ = true;
  stopping_.store(true, std::memory_order_release);
  todo_ready_.release();
  thread_.join();
}

void FileWorker::loop(int nice_increment) {
  // Linux keeps a nice value per thread: this lowers the worker's alone. A failure (a limit)
  // leaves it at the cycle thread's, which only costs the cycle its share of the CPU.
  if (nice_increment > 0) {
    const auto tid = static_cast<id_t>(::gettid());
    const int now = ::getpriority(PRIO_PROCESS, tid);
    (void)::setpriority(PRIO_PROCESS, tid, now + nice_increment);
  }
  for (;;) {
    todo_ready_.acquire();
    std::unique_ptr<WorkerJob> job;
    if (!todo_.pop(job)) {
      if (stopping_.load(std::memory_order_acquire)) break;
      continue;
    }
    if (stopping_.load(std::memory_order_acquire)) {
      job->cancelled = true;
    } else {
      job->run();
    }
    done_.push(std::move(job));  // room: in flight <= kMaxJobs
    done_ready_.release();
  }
  // Whatever is still queued comes back cancelled (submit pushes before it releases, so after
  // stop() nothing new arrives).
  std::unique_ptr<WorkerJob> job;
  while (todo_.pop(job)) {
    job->cancelled = true;
    done_.push(std::move(job));
    done_ready_.release();
  }
}

}  // namespace ltp::daemon
