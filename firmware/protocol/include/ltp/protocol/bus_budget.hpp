// Worst-case bus load of the protocol's periodic traffic for a configuration: per host cycle
// one Sync (the heartbeat), the reference frames of every joint, and one state frame per
// joint, each with worst-case bit stuffing (bit_timing.hpp). The frames are the encoder's own
// (encode_references, encode), so the budget follows any change of the message layouts.
// Aperiodic traffic (mode commands, parameter transfers, fault reports, emergency stop) is not
// periodic load; docs/protocol.md gives its worst-case burst.
#pragma once

#include <cstdint>

#include "ltp/protocol/bit_timing.hpp"
#include "ltp/protocol/frame.hpp"

namespace ltp::protocol {

struct BusConfig {
  uint8_t joint_count = 7;
  uint32_t cycle_rate_hz = 1000;
  Profile profile = Profile::fd;
  BitRates rates;
  // Whether the host sends the Sync each cycle. Classic buses need it; on FD buses the
  // reference parts carry the sequence and open the cycle themselves (links.hpp), so a host
  // may leave it out and save one frame a cycle.
  bool sync_frame = true;
};

struct BudgetLine {
  const char* what;           // "sync", "references", "state"
  uint8_t frames = 0;         // per cycle
  uint8_t payload_bytes = 0;  // of one such frame (the largest, for references)
  uint64_t bus_time_ns = 0;   // of all these frames in one cycle
};

struct BusBudget {
  BudgetLine lines[3];
  uint64_t cycle_bus_time_ns = 0;
  uint64_t cycle_period_ns = 0;
  // Load in hundredths of a percent (6931 = 69.31 %), rounded up.
  uint32_t load_centipercent = 0;
  uint32_t frames_per_second = 0;
};

enum class BudgetError : uint8_t { none, joint_count, cycle_rate, bit_rate, sync_required };

// Fills `out` unless the configuration is invalid: 1..14 joints, a rate of 1 Hz .. 100 kHz,
// bit rates of 10 kbit/s .. 10 Mbit/s (data rate at least the nominal one), and a Sync on
// classic buses.
BudgetError compute_bus_budget(const BusConfig& config, BusBudget& out);

const char* to_string(BudgetError error);

}  // namespace ltp::protocol
