// Double-buffered hand-off of the latest value from a writer to a reader of higher interrupt
// priority: the main loop hands commands to the control-tick interrupt, the control tick hands
// current setpoints to the (faster, higher-priority) current loop.
//
// The writer fills the buffer the reader is not using and publishes it with one atomic store.
// Precondition, which the board's interrupt priorities guarantee: the reader is never
// preempted by the writer (it runs at a higher priority, or the writer runs in it). Then the
// reader always sees one whole value, the writer never waits, and neither masks interrupts.
// Without that precondition (a writer able to preempt a slow reader) use SpscQueue instead.
#pragma once

#include <atomic>
#include <cstdint>

namespace ltp::board::stm32g474 {

template <class T>
class DoubleBuffer {
  static_assert(std::atomic<uint32_t>::is_always_lock_free);

 public:
  // Writer: the buffer to fill. Its contents are the value published two writes ago;
  // assign every field before publish().
  T& begin_write() { return buffers_[1u - (state_.load(std::memory_order_relaxed) & 1u)]; }

  // Writer: makes the buffer from begin_write() the latest value.
  void publish() {
    const uint32_t state = state_.load(std::memory_order_relaxed);
    // Bit 0 selects the published buffer; the rest counts publications.
    state_.store(((state & ~1u) + 2u) | (1u - (state & 1u)), std::memory_order_release);
  }

  // Reader: the latest published value (the initial value until the first publish()).
  const T& latest() const { return buffers_[state_.load(std::memory_order_acquire) & 1u]; }

  // Reader or writer: publications so far, modulo 2^31. A reader that remembers it can tell a
  // fresh value from a repeated one (e.g. for a command timeout).
  uint32_t publications() const { return state_.load(std::memory_order_acquire) >> 1; }

 private:
  T buffers_[2]{};
  std::atomic<uint32_t> state_{0};
};

}  // namespace ltp::board::stm32g474
