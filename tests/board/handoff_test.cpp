// The two hand-offs between interrupt contexts: the lock-free SPSC queue (FDCAN receive
// interrupt -> main loop) and the command double buffer (main loop -> control tick).
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "ltp/board/stm32g474/double_buffer.hpp"
#include "ltp/board/stm32g474/spsc_queue.hpp"

using ltp::board::stm32g474::DoubleBuffer;
using ltp::board::stm32g474::SpscQueue;

TEST(SpscQueue, FifoOrderAndFullQueueRefusesAndCounts) {
  SpscQueue<uint32_t, 4> q;
  uint32_t out = 0;
  EXPECT_FALSE(q.pop(out));
  for (uint32_t i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));  // full: the new element is refused, the old ones stay
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_EQ(q.size(), 4u);
  for (uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.pop(out));
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  SpscQueue<uint32_t, 8> q;
  uint32_t next_out = 0;
  for (uint32_t i = 0; i < 10'000; ++i) {
    ASSERT_TRUE(q.push(i));
    if (i % 3 != 0) {  // drain slower than filling for a while, then catch up
      uint32_t v = 0;
      ASSERT_TRUE(q.pop(v));
      EXPECT_EQ(v, next_out++);
    }
    while (q.size() >= 7) {
      uint32_t v = 0;
      ASSERT_TRUE(q.pop(v));
      EXPECT_EQ(v, next_out++);
    }
  }
  EXPECT_EQ(q.dropped(), 0u);
}

// Producer and consumer on two threads: every element arrives once, in order, unchanged
// (a torn element would break the check sum of its fields).
TEST(SpscQueue, ConcurrentProducerAndConsumerLoseNothing) {
  struct Item {
    uint32_t sequence;
    uint32_t check;
  };
  static SpscQueue<Item, 16> q;
  constexpr uint32_t kItems = 200'000;
  std::thread producer([] {
    for (uint32_t i = 0; i < kItems;) {
      if (q.push(Item{i, ~i * 2654435761u})) ++i;
    }
  });
  uint32_t expected = 0;
  while (expected < kItems) {
    Item item{};
    if (q.pop(item)) {
      ASSERT_EQ(item.sequence, expected);
      ASSERT_EQ(item.check, ~expected * 2654435761u);
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(q.size(), 0u);
}

namespace {
struct Command {
  int32_t position;
  int32_t velocity;
};
}  // namespace

TEST(DoubleBuffer, ReaderSeesInitialValueThenEachPublishedValue) {
  DoubleBuffer<Command> b;
  EXPECT_EQ(b.latest().position, 0);
  EXPECT_EQ(b.publications(), 0u);
  for (int32_t i = 1; i <= 5; ++i) {
    Command& c = b.begin_write();
    c.position = i;
    c.velocity = -i;
    b.publish();
    EXPECT_EQ(b.latest().position, i);
    EXPECT_EQ(b.latest().velocity, -i);
    EXPECT_EQ(b.publications(), static_cast<uint32_t>(i));
  }
}

// The interleaving the board produces: the control tick (reader) preempts the main loop
// (writer) in the middle of filling the next command. The tick must see the last complete
// command, never a half-written one.
TEST(DoubleBuffer, ReaderPreemptingAHalfWrittenValueSeesThePreviousWholeValue) {
  DoubleBuffer<Command> b;
  Command& first = b.begin_write();
  first = {10, 20};
  b.publish();

  Command& next = b.begin_write();
  next.position = 11;  // writer interrupted here, velocity not yet written
  const Command seen_by_tick = b.latest();
  EXPECT_EQ(seen_by_tick.position, 10);
  EXPECT_EQ(seen_by_tick.velocity, 20);
  EXPECT_EQ(b.publications(), 1u);  // the tick can tell no new command arrived

  next.velocity = 21;
  b.publish();
  EXPECT_EQ(b.latest().position, 11);
  EXPECT_EQ(b.latest().velocity, 21);
  // The writer's next buffer is never the one just published.
  EXPECT_NE(&b.begin_write(), &b.latest());
}
