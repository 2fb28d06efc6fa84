// The FDCAN1 configuration of a joint board, computed as register images and message RAM
// filter elements from the board's parameters (RM0440 FDCAN registers: CCCR, NBTP, DBTP,
// TDCR, RXGFC, IE, ILS, ILE, TXBC; standard message ID filter elements). The target driver
// (target/fdcan.cpp) writes these words while CCCR.INIT and CCE are set; everything about them
// is tested on the host (tests/board/fdcan_config_test.cpp).
//
// Acceptance filters: a joint takes only what its JointLink uses (docs/protocol.md ids):
//   Rx FIFO 1  emergency stop 0x000, mode command 0x040, its parameter request 0x300 + joint
//   Rx FIFO 0  sync 0x080, FD reference parts 0x100.., classic reference chunks 0x110..
// Every other standard frame (the other joints' states, fault reports and parameter
// traffic), every extended frame and every remote frame is rejected by the hardware, so the
// three-element FIFOs and the receive interrupt carry only this joint's traffic. The control
// frames have their own FIFO so a burst of references can never push out an emergency stop.
#pragma once

#include <array>
#include <cstdint>

#include "ltp/board/stm32g474/fdcan_bit_timing.hpp"
#include "ltp/board/stm32g474/fdcan_message_ram.hpp"

namespace ltp::board::stm32g474::fdcan {

struct FdcanSettings {
  uint32_t kernel_clock_hz = 0;
  uint32_t nominal_bit_rate_bps = 0;
  uint32_t data_bit_rate_bps = 0;  // > nominal: FD frames with bit-rate switching
  uint32_t nominal_sample_point_permille = 800;
  uint32_t data_sample_point_permille = 800;  // as board_parameters.hpp validate() checks
  uint8_t joint = 0;                          // 1..protocol::kMaxJoints
};

inline constexpr uint32_t kJointFilterCount = 5;

struct FdcanRegisterPlan {
  uint32_t cccr = 0;  // FDOE, BRSE (INIT and CCE are the driver's)
  uint32_t nbtp = 0;
  uint32_t dbtp = 0;
  uint32_t tdcr = 0;
  uint32_t rxgfc = 0;
  uint32_t ie = 0;
  uint32_t ils = 0;
  uint32_t ile = 0;
  uint32_t txbc = 0;  // TFQM 0: Tx FIFO (frames leave in the order queued)
  BitTiming nominal{};
  BitTiming data{};
  std::array<uint32_t, kJointFilterCount> standard_filters{};
};

enum class ConfigStatus : uint8_t {
  kOk,
  kBadJoint,           // 0 or above protocol::kMaxJoints
  kNominalTiming,      // nominal bit rate not exactly reachable from the kernel clock
  kDataTiming,         // data bit rate not reachable, or below the nominal rate
  kDelayCompensation,  // TDCO beyond its field at this data timing
};

// CCCR bits the plan sets (FDOE bit 8: FD operation, BRSE bit 9: bit-rate switching); the
// driver replaces exactly these in CCCR.
inline constexpr uint32_t kCccrFdoe = 1u << 8;
inline constexpr uint32_t kCccrBrse = 1u << 9;
inline constexpr uint32_t kCccrPlanMask = kCccrFdoe | kCccrBrse;

// Interrupt enables (IE) the driver uses: new message and message lost in both FIFOs on
// line 0; error passive, warning and bus-off changes on line 1.
inline constexpr uint32_t kIeRf0n = 1u << 0;
inline constexpr uint32_t kIeRf0l = 1u << 2;
inline constexpr uint32_t kIeRf1n = 1u << 3;
inline constexpr uint32_t kIeRf1l = 1u << 5;
inline constexpr uint32_t kIeEp = 1u << 17;
inline constexpr uint32_t kIeEw = 1u << 18;
inline constexpr uint32_t kIeBo = 1u << 19;

ConfigStatus plan_fdcan(const FdcanSettings& settings, FdcanRegisterPlan& out);

// What the hardware does with a standard identifier under these filters: the first enabled
// element that matches decides (store in FIFO 0 / 1, or reject); with RXGFC ANFS = reject a
// frame no element matches is dropped. Returns 0 or 1 for the FIFO, -1 for rejected.
int32_t standard_filter_destination(const uint32_t* elements, uint32_t count, uint32_t id);

}  // namespace ltp::board::stm32g474::fdcan
