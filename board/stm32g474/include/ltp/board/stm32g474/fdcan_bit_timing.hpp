// Bit timing of the FDCAN for a kernel clock and bit rate, and its register encoding
// (RM0440, FDCAN registers: FDCAN_NBTP nominal phase, FDCAN_DBTP data phase, FDCAN_TDCR transmitter
// delay
// compensation).
//
// A bit is 1 (sync) + tseg1 + tseg2 time quanta of `prescaler` kernel clocks; the sample point
// sits after sync + tseg1. The search takes the smallest prescaler that divides the bit exactly
// and fits the fields (the most quanta per bit: finest sample-point placement and resync), then
// splits the quanta to the requested sample point. A bit rate the clock cannot produce exactly is
// an error: an approximate rate would work on a bench and fail on a long, loaded bus.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::fdcan {

struct BitTiming {
  uint32_t prescaler = 0;  // kernel clocks per time quantum
  uint32_t tseg1 = 0;      // propagation + phase segment 1, in quanta
  uint32_t tseg2 = 0;      // phase segment 2, in quanta
  uint32_t sjw = 0;        // resynchronisation jump width, in quanta (set to tseg2)
  uint32_t quanta_per_bit() const { return 1 + tseg1 + tseg2; }
};

// Field ranges of the two phases (RM0440: NBRP 9 bits, NTSEG1 8, NTSEG2 7, NSJW 7;
// DBRP 5 bits, DTSEG1 5, DTSEG2 4, DSJW 4; each register field holds value - 1).
struct PhaseLimits {
  uint32_t max_prescaler;
  uint32_t max_tseg1;
  uint32_t max_tseg2;
  uint32_t max_sjw;
};
inline constexpr PhaseLimits kNominalLimits{512, 256, 128, 128};
inline constexpr PhaseLimits kDataLimits{32, 32, 16, 16};

enum class TimingStatus : uint8_t {
  kOk,
  kNotExact,     // no prescaler divides kernel clock / bit rate into a valid quanta count
  kBadArgument,  // zero clock or bit rate, sample point outside (50 %, 95 %)
  kDelayCompensationOutOfRange,  // data phase: TDCO beyond its 7-bit field
};

// sample_point_permille: e.g. 800 for 80 %. The quanta after the sample point are rounded to
// the nearest whole quantum, so the achieved point is within half a quantum of the request.
TimingStatus compute_bit_timing(uint32_t kernel_clock_hz, uint32_t bit_rate_bps,
                                uint32_t sample_point_permille, const PhaseLimits& limits,
                                BitTiming& out);

// Achieved bit rate and sample point of a timing, for reports and tests.
uint32_t bit_rate_bps(uint32_t kernel_clock_hz, const BitTiming& timing);
uint32_t sample_point_permille(const BitTiming& timing);

// Register images. NBTP: NSJW 31:25, NBRP 24:16, NTSEG1 15:8, NTSEG2 6:0.
uint32_t nbtp_register(const BitTiming& nominal);
// DBTP: TDC 23, DBRP 20:16, DTSEG1 12:8, DTSEG2 7:4, DSJW 3:0.
uint32_t dbtp_register(const BitTiming& data, bool delay_compensation);
// TDCR: TDCO 14:8 (offset of the secondary sample point from the transmitted edge, in kernel
// clocks: the data sample point, prescaler * (1 + tseg1)), TDCF 6:0 (filter window, 0: off).
// Returns kDelayCompensationOutOfRange if the offset exceeds 127.
TimingStatus tdcr_register(const BitTiming& data, uint32_t& out);

// Delay compensation is needed once the transceiver loop delay reaches a sizable part of a
// data bit; above 1 Mbit/s the driver turns it on (ISO 11898-1 allows it at any FD rate).
inline constexpr uint32_t kDelayCompensationAboveBps = 1'000'000;

}  // namespace ltp::board::stm32g474::fdcan
