#include "ltp/protocol/bus_budget.hpp"

#include "ltp/protocol/messages.hpp"

namespace ltp::protocol {

const char* to_string(BudgetError error) {
  switch (error) {
    case BudgetError::none:
      return "none";
    case BudgetError::joint_count:
      return "joint count must be 1..14";
    case BudgetError::cycle_rate:
      return "cycle rate must be 1 Hz .. 100 kHz";
    case BudgetError::bit_rate:
      return "bit rates must be 10 kbit/s .. 10 Mbit/s, data rate >= nominal";
    case BudgetError::sync_required:
      return "classic buses need the Sync (it starts the reference chunk stream)";
  }
  return "?";
}

BudgetError compute_bus_budget(const BusConfig& config, BusBudget& out) {
  if (config.joint_count < 1 || config.joint_count > kMaxJoints) return BudgetError::joint_count;
  if (config.cycle_rate_hz < 1 || config.cycle_rate_hz > 100'000) return BudgetError::cycle_rate;
  constexpr uint32_t kMinRate = 10'000;
  constexpr uint32_t kMaxRate = 10'000'000;
  const BitRates& r = config.rates;
  if (r.nominal_bit_s < kMinRate || r.nominal_bit_s > kMaxRate ||
      (config.profile == Profile::fd &&
       (r.data_bit_s < r.nominal_bit_s || r.data_bit_s > kMaxRate))) {
    return BudgetError::bit_rate;
  }
  if (config.profile == Profile::classic && !config.sync_frame) return BudgetError::sync_required;
  BusBudget b;
  const auto worst_ns = [&](const CanFrame& f) {
    return frame_duration_ns(worst_case_frame_bits(f), r);
  };

  const CanFrame sync = encode(config.profile, Sync{});
  b.lines[0] = config.sync_frame ? BudgetLine{"sync", 1, sync.length, worst_ns(sync)}
                                 : BudgetLine{"sync", 0, 0, 0};

  JointReference references[kMaxJoints] = {};
  CanFrame frames[kClassicReferenceChunks];
  const uint8_t n = encode_references(config.profile, 0, references, config.joint_count, frames);
  BudgetLine refs{"references", n, 0, 0};
  for (uint8_t i = 0; i < n; ++i) {
    refs.bus_time_ns += worst_ns(frames[i]);
    if (frames[i].length > refs.payload_bytes) refs.payload_bytes = frames[i].length;
  }
  b.lines[1] = refs;

  JointState state;
  const CanFrame state_frame = encode(config.profile, state);
  b.lines[2] = BudgetLine{"state", config.joint_count, state_frame.length,
                          config.joint_count * worst_ns(state_frame)};

  uint32_t frames_per_cycle = 0;
  for (const BudgetLine& line : b.lines) {
    b.cycle_bus_time_ns += line.bus_time_ns;
    frames_per_cycle += line.frames;
  }
  b.cycle_period_ns = 1'000'000'000ull / config.cycle_rate_hz;
  b.load_centipercent = static_cast<uint32_t>(
      (b.cycle_bus_time_ns * 10'000 + b.cycle_period_ns - 1) / b.cycle_period_ns);
  b.frames_per_second = frames_per_cycle * config.cycle_rate_hz;
  out = b;
  return BudgetError::none;
}

}  // namespace ltp::protocol
