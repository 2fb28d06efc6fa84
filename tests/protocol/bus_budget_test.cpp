// Frame lengths against ../shared/reference/facts.md (Linux include/linux/can/length.h field
// sizes, worst-case stuffing), exact stuffing bounds, and the issue's bus-load floors.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "ltp/protocol/bit_timing.hpp"
#include "ltp/protocol/bus_budget.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::protocol {
namespace {

constexpr BitRates kFdRates{1'000'000, 5'000'000};

TEST(ProtocolBitTiming, ClassicFrameLengthsMatchTheReference) {
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 8).nominal_bits, 135u);
  EXPECT_EQ(worst_case_frame_bits(true, false, false, 8).nominal_bits, 160u);
  EXPECT_EQ(frame_duration_ns(worst_case_frame_bits(false, false, false, 8), kFdRates), 135'000u);
  // 7,407 frames per second of 8 bytes at 1 Mbit/s.
  EXPECT_EQ(
      1'000'000'000u / frame_duration_ns(worst_case_frame_bits(false, false, false, 8), kFdRates),
      7407u);
  EXPECT_EQ(
      1'000'000'000u / frame_duration_ns(worst_case_frame_bits(true, false, false, 8), kFdRates),
      6250u);
}

TEST(ProtocolBitTiming, FdFrameLengthsMatchTheReference) {
  EXPECT_EQ(frame_duration_ns(worst_case_frame_bits(false, true, true, 8), kFdRates), 55'800u);
  EXPECT_EQ(frame_duration_ns(worst_case_frame_bits(false, true, true, 16), kFdRates), 71'800u);
  EXPECT_EQ(frame_duration_ns(worst_case_frame_bits(false, true, true, 64), kFdRates), 168'800u);
  EXPECT_EQ(1'000'000'000u / 55'800u, 17'921u);
  EXPECT_EQ(1'000'000'000u / 168'800u, 5'924u);
  // Without bit-rate switching everything runs at the nominal rate.
  const FrameBits no_brs = worst_case_frame_bits(false, true, false, 8);
  EXPECT_EQ(no_brs.data_bits, 0u);
  const FrameBits brs = worst_case_frame_bits(false, true, true, 8);
  EXPECT_EQ(no_brs.nominal_bits, brs.nominal_bits + brs.data_bits);
}

TEST(ProtocolBitTiming, Crc15OfAKnownSequence) {
  // CRC-15/CAN of the ASCII bytes "123456789", MSB first: 0x059E (the catalogued check value).
  uint8_t bits[72];
  const char* text = "123456789";
  for (int i = 0; i < 9; ++i) {
    for (int b = 0; b < 8; ++b) bits[i * 8 + b] = static_cast<uint8_t>((text[i] >> (7 - b)) & 1);
  }
  EXPECT_EQ(can_crc15(bits, 72), 0x059E);
}

TEST(ProtocolBitTiming, ExactStuffingLiesBetweenNoneAndWorstCase) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    CanFrame f;
    f.fd = (trial % 2) == 0;
    f.bit_rate_switch = f.fd && (trial % 4) == 0;
    f.extended = (trial % 3) == 0;
    f.id = rng() & (f.extended ? kMaxExtendedId : kMaxStandardId);
    const uint8_t fd_lengths[] = {0, 1, 8, 12, 16, 20, 24, 32, 48, 64};
    f.length = f.fd ? fd_lengths[rng() % 10] : static_cast<uint8_t>(rng() % 9);
    const uint32_t pattern = rng() % 3;  // random, all zeros, all ones: the last two stuff a lot
    for (uint8_t i = 0; i < f.length; ++i)
      f.data[i] = pattern == 0 ? static_cast<uint8_t>(rng()) : (pattern == 1 ? 0 : 0xFF);
    const FrameBits exact = exact_frame_bits(f);
    const FrameBits worst = worst_case_frame_bits(f);
    const FrameBits none = [&] {
      // Unstuffed: worst case minus its stuff bits is not exposed, so bound from below by the
      // frame's fixed fields: at least 8 bits a byte plus 44 (classic) or 60 (FD) bits.
      FrameBits b;
      b.nominal_bits = 8u * f.length + (f.fd ? 60u : 44u);
      return b;
    }();
    ASSERT_LE(exact.nominal_bits + exact.data_bits, worst.nominal_bits + worst.data_bits) << trial;
    ASSERT_GE(exact.nominal_bits + exact.data_bits, none.nominal_bits) << trial;
    if (f.bit_rate_switch) {
      ASSERT_GT(exact.data_bits, 0u);
    }
  }
}

// An independent bit stuffer: builds the classic frame's bit stream, inserts a complement after
// every 5 equal bits of the output (ISO 11898-1), checks that no 6 equal bits remain, and counts.
uint32_t stuffed_classic_bits(const CanFrame& f) {
  std::vector<uint8_t> bits;
  const auto push = [&](uint32_t v, int width) {
    for (int i = width - 1; i >= 0; --i) bits.push_back(static_cast<uint8_t>((v >> i) & 1u));
  };
  push(0, 1);  // SOF
  if (f.extended) {
    push(f.id >> 18, 11);
    push(1, 1);  // SRR
    push(1, 1);  // IDE
    push(f.id & 0x3FFFF, 18);
    push(0, 1);  // RTR
    push(0, 2);  // r1, r0
  } else {
    push(f.id, 11);
    push(0, 3);  // RTR, IDE, r0
  }
  push(f.length, 4);
  for (uint8_t i = 0; i < f.length; ++i) push(f.data[i], 8);
  push(can_crc15(bits.data(), static_cast<uint32_t>(bits.size())), 15);
  std::vector<uint8_t> out;
  int run = 0;
  for (uint8_t b : bits) {
    run = (!out.empty() && out.back() == b) ? run + 1 : 1;
    out.push_back(b);
    if (run == 5) {
      out.push_back(static_cast<uint8_t>(1 - b));
      run = 1;
    }
  }
  int same = 1;
  for (size_t i = 1; i < out.size(); ++i) {
    same = out[i] == out[i - 1] ? same + 1 : 1;
    EXPECT_LE(same, 5);
  }
  return static_cast<uint32_t>(out.size()) + 13;  // + CRC delimiter, ACK, ACK delimiter, EOF, IFS
}

TEST(ProtocolBitTiming, ExactClassicStuffingMatchesAnIndependentStuffer) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3000; ++trial) {
    CanFrame f;
    f.extended = (trial % 2) == 0;
    f.id = rng() & (f.extended ? kMaxExtendedId : kMaxStandardId);
    f.length = static_cast<uint8_t>(rng() % 9);
    const uint32_t pattern = rng() % 4;
    for (uint8_t i = 0; i < f.length; ++i) {
      f.data[i] = pattern == 0 ? static_cast<uint8_t>(rng())
                               : (pattern == 1 ? 0 : (pattern == 2 ? 0xFF : 0x0F));
    }
    ASSERT_EQ(exact_frame_bits(f).nominal_bits, stuffed_classic_bits(f)) << trial;
  }
  // A zero-filled 8-byte frame with identifier 0 needs a stuff bit every 5 bits, fewer than
  // the worst case's every 4 (the worst case needs runs that continue the stuff bit's value).
  CanFrame zeros;
  zeros.length = 8;
  EXPECT_LT(exact_frame_bits(zeros).nominal_bits, worst_case_frame_bits(zeros).nominal_bits);
}

struct Floor {
  uint8_t joints;
  uint32_t rate_hz;
  Profile profile;
  uint32_t nominal_bit_s;
  uint32_t data_bit_s;
  uint32_t max_centipercent;
};

TEST(ProtocolBusBudget, MeetsTheIssueFloors) {
  const Floor floors[] = {
      {7, 1000, Profile::fd, 1'000'000, 5'000'000, 7000},
      {14, 500, Profile::fd, 1'000'000, 5'000'000, 7000},
      {7, 250, Profile::classic, 1'000'000, 1'000'000, 6000},
  };
  for (const Floor& f : floors) {
    BusConfig c;
    c.joint_count = f.joints;
    c.cycle_rate_hz = f.rate_hz;
    c.profile = f.profile;
    c.rates = BitRates{f.nominal_bit_s, f.data_bit_s};
    BusBudget b;
    ASSERT_EQ(compute_bus_budget(c, b), BudgetError::none);
    EXPECT_LE(b.load_centipercent, f.max_centipercent)
        << int{f.joints} << " joints " << f.rate_hz << " Hz";
    RecordProperty(std::to_string(f.joints) + "j_" + std::to_string(f.rate_hz) + "hz",
                   std::to_string(b.load_centipercent));
  }
}

TEST(ProtocolBusBudget, SumsTheEncodersOwnFrames) {
  BusConfig c;  // 7 joints, 1 kHz, FD 1/5 Mbit/s
  BusBudget b;
  ASSERT_EQ(compute_bus_budget(c, b), BudgetError::none);
  // Sync (1 byte), references (2 parts: 5 records in 64 bytes, 2 in 24), 7 states (8 bytes).
  const auto ns = [](uint8_t length) {
    return frame_duration_ns(worst_case_frame_bits(false, true, true, length), kFdRates);
  };
  EXPECT_EQ(b.lines[0].bus_time_ns, ns(1));
  EXPECT_EQ(b.lines[1].frames, 2);
  EXPECT_EQ(b.lines[1].bus_time_ns, ns(64) + ns(24));
  EXPECT_EQ(b.lines[2].bus_time_ns, 7 * ns(8));
  EXPECT_EQ(b.cycle_bus_time_ns, ns(1) + ns(64) + ns(24) + 7 * ns(8));
  EXPECT_EQ(b.cycle_period_ns, 1'000'000u);
  EXPECT_EQ(b.frames_per_second, 10'000u);
  EXPECT_EQ(b.load_centipercent, (b.cycle_bus_time_ns * 10'000 + 999'999) / 1'000'000);
}

TEST(ProtocolBusBudget, FdWithoutSyncSavesOneFrameACycle) {
  const struct {
    uint8_t joints;
    uint32_t rate_hz;
  } cases[] = {{7, 1000}, {14, 500}};
  for (const auto& c : cases) {
    BusConfig with;
    with.joint_count = c.joints;
    with.cycle_rate_hz = c.rate_hz;
    BusConfig without = with;
    without.sync_frame = false;
    BusBudget a, b;
    ASSERT_EQ(compute_bus_budget(with, a), BudgetError::none);
    ASSERT_EQ(compute_bus_budget(without, b), BudgetError::none);
    EXPECT_EQ(b.lines[0].frames, 0);
    EXPECT_EQ(a.cycle_bus_time_ns - b.cycle_bus_time_ns,
              frame_duration_ns(worst_case_frame_bits(false, true, true, 1), kFdRates));
    EXPECT_EQ(a.frames_per_second - b.frames_per_second, c.rate_hz);
    EXPECT_LT(b.load_centipercent, a.load_centipercent);
  }
  BusConfig classic;
  classic.profile = Profile::classic;
  classic.sync_frame = false;
  BusBudget b;
  EXPECT_EQ(compute_bus_budget(classic, b), BudgetError::sync_required);
}

TEST(ProtocolBusBudget, RejectsInvalidConfigurations) {
  BusBudget b;
  b.load_centipercent = 1234;
  BusConfig c;
  c.joint_count = 0;
  EXPECT_EQ(compute_bus_budget(c, b), BudgetError::joint_count);
  c.joint_count = 15;
  EXPECT_EQ(compute_bus_budget(c, b), BudgetError::joint_count);
  c = BusConfig{};
  c.cycle_rate_hz = 0;
  EXPECT_EQ(compute_bus_budget(c, b), BudgetError::cycle_rate);
  c = BusConfig{};
  c.rates.data_bit_s = 500'000;  // below the nominal rate
  EXPECT_EQ(compute_bus_budget(c, b), BudgetError::bit_rate);
  c = BusConfig{};
  c.rates.nominal_bit_s = 9'999;
  EXPECT_EQ(compute_bus_budget(c, b), BudgetError::bit_rate);
  EXPECT_EQ(b.load_centipercent, 1234u);  // untouched
}

}  // namespace
}  // namespace ltp::protocol
