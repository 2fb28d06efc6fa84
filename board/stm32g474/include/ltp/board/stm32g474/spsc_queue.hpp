// Lock-free single-producer single-consumer ring of fixed capacity, statically allocated.
//
// One context only pushes (e.g. the FDCAN receive interrupt), one only pops (the main loop);
// either may preempt the other at any instruction. The producer owns `head_`, the consumer
// `tail_`; each publishes its index with release order after touching the slot, and reads the
// other's with acquire order, so a slot is never read before it is fully written nor rewritten
// before it is fully read. On the Cortex-M4 the 32-bit atomics are plain loads and stores with a
// DMB (no LDREX/STREX loop, no interrupt masking), so both operations take constant time.
// A full queue refuses the new element and counts it: the oldest data is kept, loss is visible.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace ltp::board::stm32g474 {

template <class T, uint32_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "SpscQueue: capacity must be a power of two (indices wrap by masking)");
  static_assert(std::atomic<uint32_t>::is_always_lock_free);

 public:
  // Producer side. Returns false, and counts a drop, if the queue is full.
  bool push(const T& value) {
    const uint32_t head = head_.load(std::memory_order_relaxed);
    const uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail == Capacity) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (Capacity - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. Returns false if the queue is empty.
  bool pop(T& out) {
    const uint32_t tail = tail_.load(std::memory_order_relaxed);
    const uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Either side; exact for the calling side, a lower bound of the other side's view.
  uint32_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr uint32_t capacity() { return Capacity; }
  // Elements refused because the queue was full, since construction (written by the producer).
  uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<T, Capacity> slots_{};
  // Free-running indices: their difference is the fill level, correct across 2^32 wrap.
  std::atomic<uint32_t> head_{0};
  std::atomic<uint32_t> tail_{0};
  std::atomic<uint32_t> dropped_{0};
};

}  // namespace ltp::board::stm32g474
