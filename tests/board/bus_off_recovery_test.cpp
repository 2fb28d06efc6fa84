// The FDCAN bus-off recovery policy (board/stm32g474 bus_off_recovery.hpp).
#include <gtest/gtest.h>

#include "ltp/board/stm32g474/bus_off_recovery.hpp"

namespace fd = ltp::board::stm32g474::fdcan;

TEST(BusOffRecovery, HealthyBusNeedsNothing) {
  fd::BusOffRecovery r;
  for (uint32_t t = 0; t < 10'000; ++t) ASSERT_EQ(r.poll(false, t), fd::BusAction::kNone);
  EXPECT_EQ(r.state(), fd::BusState::kActive);
  EXPECT_EQ(r.bus_off_count(), 0u);
}

TEST(BusOffRecovery, RestartsAfterTheHoldOffAndWaitsForTheBus) {
  fd::BusOffRecovery r;  // 10 ms initial hold-off
  EXPECT_EQ(r.poll(true, 100), fd::BusAction::kNone);
  EXPECT_EQ(r.state(), fd::BusState::kHoldOff);
  EXPECT_EQ(r.poll(true, 109), fd::BusAction::kNone);  // not yet: 9 ms
  EXPECT_EQ(r.poll(true, 110), fd::BusAction::kLeaveInit);
  EXPECT_EQ(r.state(), fd::BusState::kRecovering);
  // The controller still counts recessive bits: bus-off stays set, nothing more to do.
  EXPECT_EQ(r.poll(true, 111), fd::BusAction::kNone);
  EXPECT_EQ(r.poll(true, 112), fd::BusAction::kNone);
  EXPECT_EQ(r.poll(false, 113), fd::BusAction::kNone);
  EXPECT_EQ(r.state(), fd::BusState::kActive);
  EXPECT_EQ(r.bus_off_count(), 1u);
  EXPECT_EQ(r.restarts(), 1u);
}

TEST(BusOffRecovery, PersistentFaultBacksOffExponentiallyUpToTheCap) {
  fd::BusOffRecovery r;
  uint32_t t = 1'000;
  uint32_t expected_hold_off = 10;
  for (int round = 0; round < 12; ++round) {
    ASSERT_EQ(r.poll(true, t), fd::BusAction::kNone);
    ASSERT_EQ(r.hold_off_ms(), expected_hold_off) << "round " << round;
    ASSERT_EQ(r.poll(true, t + expected_hold_off - 1), fd::BusAction::kNone);
    ASSERT_EQ(r.poll(true, t + expected_hold_off), fd::BusAction::kLeaveInit);
    t += expected_hold_off;
    ASSERT_EQ(r.poll(false, t + 2), fd::BusAction::kNone);  // back on the bus briefly...
    t += 5;                                                 // ...and bus-off again 5 ms later
    expected_hold_off = expected_hold_off * 2 > 1'000 ? 1'000 : expected_hold_off * 2;
  }
  EXPECT_EQ(r.hold_off_ms(), 1'000u);
  EXPECT_EQ(r.bus_off_count(), 12u);
}

TEST(BusOffRecovery, StableBusResetsTheHoldOff) {
  fd::BusOffRecovery r;
  r.poll(true, 0);
  ASSERT_EQ(r.poll(true, 10), fd::BusAction::kLeaveInit);
  r.poll(false, 11);
  r.poll(true, 20);  // again within 2 s of the restart: doubled
  EXPECT_EQ(r.hold_off_ms(), 20u);
  ASSERT_EQ(r.poll(true, 40), fd::BusAction::kLeaveInit);
  r.poll(false, 41);
  r.poll(true, 40 + 2'000);  // 2 s after the restart: a new, unrelated bus-off
  EXPECT_EQ(r.hold_off_ms(), 10u);
}

TEST(BusOffRecovery, MillisecondClockWrapIsHarmless) {
  fd::BusOffRecovery r;
  const uint32_t t0 = 0xFFFFFFFBu;
  r.poll(true, t0);
  EXPECT_EQ(r.poll(true, t0 + 9), fd::BusAction::kNone);  // wraps to 4
  EXPECT_EQ(r.poll(true, t0 + 10), fd::BusAction::kLeaveInit);
}
