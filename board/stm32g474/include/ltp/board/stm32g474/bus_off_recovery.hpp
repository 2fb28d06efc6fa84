// Bus-off recovery policy of the FDCAN driver. The logic is here, portable and host-tested;
// target/fdcan.cpp feeds it the protocol status register and carries out its answer.
//
// What the hardware does (RM0440 FDCAN, and ISO 11898-1 fault confinement): when the transmit
// error counter passes 255 the FDCAN goes bus-off, sets PSR.BO and CCCR.INIT and stops
// taking part in bus traffic. Software restarts it by clearing CCCR.INIT; the FDCAN then waits
// for 129 occurrences of 11 consecutive recessive bits before it joins the bus again (PSR.BO
// clears, the error counters restart from 0).
//
// Why not restart at once: a joint that keeps going bus-off (a wrong bit rate, a broken
// transceiver, a short on the bus) would keep disturbing the bus every ~1.4 ms at 1 Mbit/s.
// So the first restart waits `initial_hold_off_ms`, each bus-off within `stable_ms` of the
// previous restart doubles the hold-off up to `max_hold_off_ms`, and a bus that stays healthy
// for `stable_ms` resets it. A bus-off joint hears no host commands, so its joint module's
// watchdog puts it into safe stop on its own; recovery never re-arms the joint.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::fdcan {

struct BusOffPolicy {
  uint32_t initial_hold_off_ms = 10;
  uint32_t max_hold_off_ms = 1'000;
  uint32_t stable_ms = 2'000;
};

enum class BusState : uint8_t {
  kActive,      // on the bus (error active or passive)
  kHoldOff,     // bus-off seen, waiting before the restart
  kRecovering,  // INIT cleared: the controller counts the 129 x 11 recessive bits
};

enum class BusAction : uint8_t { kNone, kLeaveInit };

class BusOffRecovery {
 public:
  explicit constexpr BusOffRecovery(const BusOffPolicy& policy = {})
      : policy_(policy), hold_off_ms_(policy.initial_hold_off_ms) {}

  // Called periodically (the main loop, every millisecond or so) with PSR.BO and a
  // millisecond clock (wraps modulo 2^32). Returns what the driver must do now.
  constexpr BusAction poll(bool bus_off, uint32_t now_ms) {
    switch (state_) {
      case BusState::kActive:
        if (bus_off) {
          ++bus_off_count_;
          // Another bus-off soon after the last restart: the cause persists; back off more.
          if (restarted_ && now_ms - restart_ms_ < policy_.stable_ms) {
            hold_off_ms_ = hold_off_ms_ * 2 > policy_.max_hold_off_ms ? policy_.max_hold_off_ms
                                                                      : hold_off_ms_ * 2;
          } else {
            hold_off_ms_ = policy_.initial_hold_off_ms;
          }
          state_ = BusState::kHoldOff;
          since_ms_ = now_ms;
        }
        return BusAction::kNone;
      case BusState::kHoldOff:
        if (now_ms - since_ms_ >= hold_off_ms_) {
          state_ = BusState::kRecovering;
          restarted_ = true;
          restart_ms_ = now_ms;
          ++restarts_;
          return BusAction::kLeaveInit;
        }
        return BusAction::kNone;
      case BusState::kRecovering:
        if (!bus_off) state_ = BusState::kActive;  // 129 x 11 recessive bits seen: back on
        return BusAction::kNone;
    }
    return BusAction::kNone;
  }

  BusState state() const { return state_; }
  uint32_t bus_off_count() const { return bus_off_count_; }
  uint32_t restarts() const { return restarts_; }
  uint32_t hold_off_ms() const { return hold_off_ms_; }

 private:
  BusOffPolicy policy_;
  BusState state_ = BusState::kActive;
  uint32_t hold_off_ms_;
  uint32_t since_ms_ = 0;
  uint32_t restart_ms_ = 0;
  bool restarted_ = false;
  uint32_t bus_off_count_ = 0;
  uint32_t restarts_ = 0;
};

}  // namespace ltp::board::stm32g474::fdcan
