#include "ltp/board/stm32g474/fdcan_config.hpp"

#include "ltp/protocol/messages.hpp"

namespace ltp::board::stm32g474::fdcan {

namespace {

// RXGFC: LSS 20:16 standard filters in use, LSE 27:24 extended ones; ANFS 5:4 and ANFE 3:2
// = 10 (reject non-matching); RRFS bit 1 and RRFE bit 0 (reject remote frames).
constexpr uint32_t kRxgfcLssShift = 16;
constexpr uint32_t kAnfsReject = 0x2u << 4;
constexpr uint32_t kAnfeReject = 0x2u << 2;
constexpr uint32_t kRrfs = 1u << 1;
constexpr uint32_t kRrfe = 1u << 0;
// ILS groups (G4): RXFIFO0 bit 0, RXFIFO1 bit 1, SMSG 2, TFERR 3, MISC 4, BERR 5, PERR 6.
// Both error groups go to line 1 (the bus-state flags EP, EW, BO are in them); the FIFO
// groups stay on line 0.
constexpr uint32_t kIlsBerr = 1u << 5;
constexpr uint32_t kIlsPerr = 1u << 6;
constexpr uint32_t kIleEint0 = 1u << 0;
constexpr uint32_t kIleEint1 = 1u << 1;

bool store(uint32_t element, int32_t& fifo) {
  const auto action = static_cast<FilterAction>((element >> 27) & 0x7u);
  switch (action) {
    case FilterAction::kStoreFifo0:
    case FilterAction::kSetPriorityStoreFifo0:
      fifo = 0;
      return true;
    case FilterAction::kStoreFifo1:
    case FilterAction::kSetPriorityStoreFifo1:
      fifo = 1;
      return true;
    case FilterAction::kReject:
      fifo = -1;
      return true;
    case FilterAction::kDisable:
    case FilterAction::kSetPriority:
      return false;  // no store decision of its own
  }
  return false;
}

}  // namespace

ConfigStatus plan_fdcan(const FdcanSettings& s, FdcanRegisterPlan& out) {
  if (s.joint == 0 || s.joint > protocol::kMaxJoints) return ConfigStatus::kBadJoint;
  FdcanRegisterPlan plan;
  if (compute_bit_timing(s.kernel_clock_hz, s.nominal_bit_rate_bps, s.nominal_sample_point_permille,
                         kNominalLimits, plan.nominal) != TimingStatus::kOk) {
    return ConfigStatus::kNominalTiming;
  }
  if (s.data_bit_rate_bps < s.nominal_bit_rate_bps ||
      compute_bit_timing(s.kernel_clock_hz, s.data_bit_rate_bps, s.data_sample_point_permille,
                         kDataLimits, plan.data) != TimingStatus::kOk) {
    return ConfigStatus::kDataTiming;
  }
  const bool bit_rate_switch = s.data_bit_rate_bps > s.nominal_bit_rate_bps;
  const bool delay_compensation =
      bit_rate_switch && s.data_bit_rate_bps > kDelayCompensationAboveBps;
  plan.nbtp = nbtp_register(plan.nominal);
  plan.dbtp = dbtp_register(plan.data, delay_compensation);
  if (delay_compensation && tdcr_register(plan.data, plan.tdcr) != TimingStatus::kOk) {
    return ConfigStatus::kDelayCompensation;
  }
  // FD operation on always: an FD-enabled node receives classic frames too; bit-rate switching
  // only when the data phase is faster.
  plan.cccr = kCccrFdoe | (bit_rate_switch ? kCccrBrse : 0u);

  const uint32_t joint = s.joint;
  const uint32_t classic_last =
      protocol::kIdReferenceClassicBase + protocol::kClassicReferenceChunks - 1;
  const uint32_t fd_last = protocol::kIdReferenceFdBase + protocol::kFdReferenceParts - 1;
  // Every id is a protocol constant of at most 11 bits (static_asserts below), so the encoders
  // cannot refuse them.
  static_assert(protocol::kIdParameterRequestBase + protocol::kMaxJoints <= kMaxStandardId);
  static_assert(protocol::kIdReferenceClassicBase + protocol::kClassicReferenceChunks - 1 <
                protocol::kIdStateBase);
  encode_standard_filter(FilterType::kDual, FilterAction::kStoreFifo1, protocol::kIdEmergencyStop,
                         protocol::kIdModeCommand, plan.standard_filters[0]);
  encode_standard_filter(FilterType::kDual, FilterAction::kStoreFifo1,
                         protocol::kIdParameterRequestBase + joint,
                         protocol::kIdParameterRequestBase + joint, plan.standard_filters[1]);
  encode_standard_filter(FilterType::kDual, FilterAction::kStoreFifo0, protocol::kIdSync,
                         protocol::kIdSync, plan.standard_filters[2]);
  encode_standard_filter(FilterType::kRange, FilterAction::kStoreFifo0,
                         protocol::kIdReferenceFdBase, fd_last, plan.standard_filters[3]);
  encode_standard_filter(FilterType::kRange, FilterAction::kStoreFifo0,
                         protocol::kIdReferenceClassicBase, classic_last, plan.standard_filters[4]);

  plan.rxgfc = (kJointFilterCount << kRxgfcLssShift) | kAnfsReject | kAnfeReject | kRrfs | kRrfe;
  plan.ie = kIeRf0n | kIeRf0l | kIeRf1n | kIeRf1l | kIeEp | kIeEw | kIeBo;
  plan.ils = kIlsBerr | kIlsPerr;
  plan.ile = kIleEint0 | kIleEint1;
  plan.txbc = 0;
  out = plan;
  return ConfigStatus::kOk;
}

int32_t standard_filter_destination(const uint32_t* elements, uint32_t count, uint32_t id) {
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t element = elements[i];
    const auto action = static_cast<FilterAction>((element >> 27) & 0x7u);
    if (action == FilterAction::kDisable || !standard_filter_matches(element, id)) continue;
    int32_t fifo = -1;
    if (store(element, fifo)) return fifo;
  }
  return -1;  // ANFS = reject
}

}  // namespace ltp::board::stm32g474::fdcan
