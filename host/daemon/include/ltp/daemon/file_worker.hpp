// One thread beside the cycle thread that does the daemon's file work (reading, renaming and
// exporting demonstrations, planning replays), so that a request which takes as long as its
// file never sits in a cycle (issue 7: ltpd on absolute deadlines).
//
// The cycle thread hands jobs over and takes finished ones back through two bounded
// single-producer single-consumer queues (no lock, so the cycle thread never waits for the
// worker, whatever the worker's scheduling); a semaphore wakes the worker. The worker runs the
// jobs one at a time in the order given. Everything a job reads it carries (copies of the
// cycle thread's state taken when the request arrived); everything it produces it keeps until
// the cycle thread takes it back: the two threads share no other data.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <memory>
#include <semaphore>
#include <thread>

namespace ltp::daemon {

// A bounded queue between exactly one producer thread and one consumer thread. Neither side
// blocks: push fails when full, pop when empty. The acquire/release pair on the indices makes
// the slot's contents visible to the other side.
template <typename T, std::size_t N>
class SpscQueue {
 public:
  bool push(T&& value) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == N) return false;
    slots_[tail % N] = std::move(value);
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  bool pop(T& out) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    out = std::move(slots_[head % N]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

 private:
  std::array<T, N> slots_{};
  std::atomic<std::size_t> head_{0};  // next to pop (the consumer's)
  std::atomic<std::size_t> tail_{0};  // next to push (the producer's)
};

// A job for the worker: run() is called in the worker thread, unless the worker was stopped
// before it got there (then `cancelled` is set and run() is not called).
struct WorkerJob {
  virtual ~WorkerJob() = default;
  virtual void run() = 0;
  bool cancelled = false;
};

class FileWorker {
 public:
  // Jobs handed over and not yet taken back, at most. ltpd has at most one request pending per
  // control client (16 clients), so 32 leaves room.
  static constexpr std::size_t kMaxJobs = 32;

  // Starts the thread. It inherits the caller's scheduling (start it before switching the
  // cycle thread to SCHED_FIFO, so file work runs below the cycle) and lowers its own nice
  // value by `nice_increment` (10: under the normal scheduler the cycle thread then gets about
  // nine times the worker's share of a busy CPU; no privilege needed).
  explicit FileWorker(int nice_increment = 10);
  ~FileWorker();  // stop()
  FileWorker(const FileWorker&) = delete;
  FileWorker& operator=(const FileWorker&) = delete;

  // The owning (cycle) thread only. Hands a job over; gives it back (nothing done) when
  // kMaxJobs are in flight or the worker was stopped.
  std::unique_ptr<WorkerJob> submit(std::unique_ptr<WorkerJob> job);
  // The owning thread only. A finished (or cancelled) job, in submission order; nullptr when
  // none is ready. Never blocks.
  std::unique_ptr<WorkerJob> take_done();
  // Jobs submitted and not yet taken back.
  std::size_t in_flight() const { return in_flight_; }
  // Blocks the owning thread up to timeout_ms until a job may have finished (for synchronous
  // use, never in a cycle); then take_done() looks. False on timeout.
  bool wait_done(int timeout_ms);
  // Lets the job now running finish, cancels the queued ones (they come back through
  // take_done with `cancelled` set) and joins the thread. Idempotent.
  void stop();
  bool stopped() const { return stopped_; }
  // Any thread: stop() has begun (no job starts any more).
  bool stopping() const { return stopping_.load(std::memory_order_acquire); }

 private:
  void loop(int nice_increment);

  SpscQueue<std::unique_ptr<WorkerJob>, kMaxJobs> todo_;
  SpscQueue<std::unique_ptr<WorkerJob>, kMaxJobs> done_;
  std::counting_semaphore<> todo_ready_{0};
  std::counting_semaphore<> done_ready_{0};
  std::atomic<bool> stopping_{false};
  std::size_t in_flight_ = 0;  // the owning thread's count
  bool stopped_ = false;
  std::thread thread_;
};

}  // namespace ltp::daemon
