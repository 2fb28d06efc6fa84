// FDCAN1 register plan of a joint board (board/stm32g474 fdcan_config): register images
// against RM0440's field positions, and the acceptance filters against the protocol: a joint
// stores exactly the identifiers its JointLink acts on, and nothing the link would use is
// rejected by the hardware.
#include <gtest/gtest.h>

#include <set>

#include "ltp/board/stm32g474/fdcan_config.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"

namespace fd = ltp::board::stm32g474::fdcan;
namespace proto = ltp::protocol;

namespace {

constexpr uint32_t kClock = 170'000'000;

fd::FdcanSettings settings(uint8_t joint, uint32_t nominal, uint32_t data) {
  fd::FdcanSettings s;
  s.kernel_clock_hz = kClock;
  s.nominal_bit_rate_bps = nominal;
  s.data_bit_rate_bps = data;
  s.joint = joint;
  return s;
}

// The identifiers a joint needs, listed from the protocol's definitions (docs/protocol.md):
// fifo 1 for control frames, fifo 0 for the cycle's sync and references.
int32_t expected_destination(uint8_t joint, uint32_t id) {
  if (id == proto::kIdEmergencyStop || id == proto::kIdModeCommand) return 1;
  if (id == proto::kIdParameterRequestBase + joint) return 1;
  if (id == proto::kIdSync) return 0;
  if (id >= proto::kIdReferenceFdBase && id < proto::kIdReferenceFdBase + proto::kFdReferenceParts)
    return 0;
  if (id >= proto::kIdReferenceClassicBase &&
      id < proto::kIdReferenceClassicBase + proto::kClassicReferenceChunks) {
    return 0;
  }
  return -1;
}

}  // namespace

TEST(FdcanConfig, FdPlanRegisterImagesAt1And5Mbps) {
  fd::FdcanRegisterPlan plan;
  ASSERT_EQ(fd::plan_fdcan(settings(3, 1'000'000, 5'000'000), plan), fd::ConfigStatus::kOk);
  // Nominal: 170 quanta of one clock each, 80 % sample point: tseg1 135, tseg2 34.
  EXPECT_EQ(plan.nominal.prescaler, 1u);
  EXPECT_EQ(plan.nominal.quanta_per_bit(), 170u);
  EXPECT_EQ(fd::sample_point_permille(plan.nominal), 800u);
  EXPECT_EQ((plan.nbtp >> 16) & 0x1FFu, 0u);  // NBRP = prescaler - 1
  EXPECT_EQ(((plan.nbtp >> 8) & 0xFFu) + 1, plan.nominal.tseg1);
  EXPECT_EQ((plan.nbtp & 0x7Fu) + 1, plan.nominal.tseg2);
  // Data: 34 quanta, delay compensation on (above 1 Mbit/s), TDCO = the sample point in clocks.
  EXPECT_EQ(fd::bit_rate_bps(kClock, plan.data), 5'000'000u);
  EXPECT_EQ(plan.data.quanta_per_bit(), 34u);
  EXPECT_NE(plan.dbtp & (1u << 23), 0u);
  EXPECT_EQ((plan.tdcr >> 8) & 0x7Fu, plan.data.prescaler * (1 + plan.data.tseg1));
  EXPECT_EQ(plan.tdcr & 0x7Fu, 0u);  // TDCF filter window off
  // CCCR: FDOE (bit 8) and BRSE (bit 9); INIT/CCE are the driver's.
  EXPECT_EQ(plan.cccr, (1u << 8) | (1u << 9));
  // RXGFC: LSS = 5 standard filters (20:16), LSE = 0, ANFS = ANFE = 10 (reject), RRFS, RRFE.
  EXPECT_EQ(plan.rxgfc, (5u << 16) | (2u << 4) | (2u << 2) | 2u | 1u);
  // Interrupts: both Rx FIFOs' new-message and lost flags on line 0, bus state on line 1.
  EXPECT_EQ(plan.ie,
            (1u << 0) | (1u << 2) | (1u << 3) | (1u << 5) | (1u << 17) | (1u << 18) | (1u << 19));
  EXPECT_EQ(plan.ils & 0x3u, 0u);  // RXFIFO0/1 groups on line 0
  EXPECT_EQ(plan.ils, (1u << 5) | (1u << 6));
  EXPECT_EQ(plan.ile, 3u);
  EXPECT_EQ(plan.txbc, 0u);  // TFQM = 0: FIFO order
}

TEST(FdcanConfig, ClassicPlanHasNoBitRateSwitchNorDelayCompensation) {
  fd::FdcanRegisterPlan plan;
  ASSERT_EQ(fd::plan_fdcan(settings(1, 1'000'000, 1'000'000), plan), fd::ConfigStatus::kOk);
  EXPECT_EQ(plan.cccr, 1u << 8);
  EXPECT_EQ(plan.dbtp & (1u << 23), 0u);
  EXPECT_EQ(plan.tdcr, 0u);
}

TEST(FdcanConfig, BadSettingsAreRefusedAndLeaveThePlanUntouched) {
  fd::FdcanRegisterPlan plan;
  plan.nbtp = 0xDEADBEEF;
  EXPECT_EQ(fd::plan_fdcan(settings(0, 1'000'000, 5'000'000), plan), fd::ConfigStatus::kBadJoint);
  EXPECT_EQ(fd::plan_fdcan(settings(proto::kMaxJoints + 1, 1'000'000, 5'000'000), plan),
            fd::ConfigStatus::kBadJoint);
  EXPECT_EQ(fd::plan_fdcan(settings(1, 3'000'000, 5'000'000), plan),
            fd::ConfigStatus::kNominalTiming);
  EXPECT_EQ(fd::plan_fdcan(settings(1, 1'000'000, 3'000'000), plan), fd::ConfigStatus::kDataTiming);
  EXPECT_EQ(fd::plan_fdcan(settings(1, 1'000'000, 500'000), plan), fd::ConfigStatus::kDataTiming);
  EXPECT_EQ(plan.nbtp, 0xDEADBEEFu);
}

TEST(FdcanConfig, FiltersStoreExactlyTheJointsIdentifiers) {
  for (uint8_t joint = 1; joint <= proto::kMaxJoints; ++joint) {
    fd::FdcanRegisterPlan plan;
    ASSERT_EQ(fd::plan_fdcan(settings(joint, 1'000'000, 5'000'000), plan), fd::ConfigStatus::kOk);
    uint32_t stored = 0;
    for (uint32_t id = 0; id <= 0x7FF; ++id) {
      const int32_t got = fd::standard_filter_destination(
          plan.standard_filters.data(), static_cast<uint32_t>(plan.standard_filters.size()), id);
      ASSERT_EQ(got, expected_destination(joint, id))
          << "joint " << int{joint} << " id 0x" << std::hex << id;
      stored += got >= 0 ? 1u : 0u;
    }
    // 3 control ids + sync + 3 FD parts + the classic chunks.
    EXPECT_EQ(stored, 4u + proto::kFdReferenceParts + proto::kClassicReferenceChunks);
  }
}

// The hardware's rejections are safe: for every identifier the filters drop, the joint's link
// (either profile) produces no event, so no frame the joint would act on is lost.
TEST(FdcanConfig, NothingRejectedWouldHaveMadeTheLinkAct) {
  for (uint8_t joint = 1; joint <= proto::kMaxJoints; ++joint) {
    fd::FdcanRegisterPlan plan;
    ASSERT_EQ(fd::plan_fdcan(settings(joint, 1'000'000, 5'000'000), plan), fd::ConfigStatus::kOk);
    for (const proto::Profile profile : {proto::Profile::classic, proto::Profile::fd}) {
      proto::JointLink link(joint, profile);
      for (uint32_t id = 0; id <= 0x7FF; ++id) {
        if (fd::standard_filter_destination(plan.standard_filters.data(),
                                            static_cast<uint32_t>(plan.standard_filters.size()),
                                            id) >= 0) {
          continue;
        }
        for (const uint8_t length : {uint8_t{8}, uint8_t{64}}) {
          proto::CanFrame frame;
          frame.id = id;
          frame.fd = length > 8;
          frame.bit_rate_switch = frame.fd;
          frame.length = length;
          for (uint8_t i = 0; i < length; ++i) frame.data[i] = static_cast<uint8_t>(id + i);
          proto::JointEvent event = proto::JointEvent::sync;
          link.receive(frame, event);
          ASSERT_EQ(event, proto::JointEvent::none)
              << "joint " << int{joint} << " id 0x" << std::hex << id;
        }
      }
    }
  }
}

TEST(FdcanConfig, FirstMatchingElementDecidesAndRejectElementsReject) {
  std::array<uint32_t, 3> elements{};
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kDual, fd::FilterAction::kReject, 0x105,
                                         0x105, elements[0]));
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kRange, fd::FilterAction::kStoreFifo0,
                                         0x100, 0x10F, elements[1]));
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kRange, fd::FilterAction::kDisable, 0x000,
                                         0x7FF, elements[2]));
  EXPECT_EQ(fd::standard_filter_destination(elements.data(), 3, 0x105), -1);
  EXPECT_EQ(fd::standard_filter_destination(elements.data(), 3, 0x104), 0);
  EXPECT_EQ(fd::standard_filter_destination(elements.data(), 3, 0x200),
            -1);  // disabled element: no match
}
