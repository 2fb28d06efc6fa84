#include "ltp/board/stm32g474/fdcan_message_ram.hpp"

namespace ltp::board::stm32g474::fdcan {

namespace {

constexpr uint32_t kDataWordsOffset = 2;

}  // namespace

EncodeStatus encode_tx_element(const CanFrame& frame, uint8_t message_marker, BufferElement& out) {
  if (frame.extended ? frame.id > kMaxExtendedId : frame.id > kMaxStandardId) {
    return EncodeStatus::kIdOutOfRange;
  }
  if (frame.length > (frame.fd ? kMaxFdLength : kMaxClassicLength)) {
    return EncodeStatus::kLengthTooLong;
  }
  if (frame.bit_rate_switch && !frame.fd) return EncodeStatus::kInvalidFlags;

  uint32_t word0 = frame.extended ? (frame.id | kWord0Xtd) : (frame.id << kStandardIdShift);

  const uint8_t dlc = dlc_for_length(frame.length);
  uint32_t word1 =
      (uint32_t{message_marker} << kTxWord1MessageMarkerShift) | (uint32_t{dlc} << kWord1DlcShift);
  if (frame.fd) word1 |= kWord1Fdf;
  if (frame.bit_rate_switch) word1 |= kWord1Brs;

  out.fill(0);
  out[0] = word0;
  out[1] = word1;
  // Little-endian packing: data byte 0 is bits 7:0 of the first data word (RM0440 Table
  // "Tx buffer and FIFO element"). Bytes past `length` up to the DLC's size stay zero (padding).
  // Whole words first (four bytes, one store), then the last partial word.
  const uint32_t whole = frame.length / 4u;
  for (uint32_t w = 0; w < whole; ++w) {
    const uint8_t* b = frame.data + 4 * w;
    out[kDataWordsOffset + w] =
        uint32_t{b[0]} | (uint32_t{b[1]} << 8) | (uint32_t{b[2]} << 16) | (uint32_t{b[3]} << 24);
  }
  for (uint32_t i = 4 * whole; i < frame.length; ++i) {
    out[kDataWordsOffset + i / 4] |= uint32_t{frame.data[i]} << (8 * (i % 4));
  }
  return EncodeStatus::kOk;
}

RxElement decode_rx_element(const BufferElement& words) {
  RxElement element;
  const uint32_t word0 = words[0];
  const uint32_t word1 = words[1];
  CanFrame& frame = element.frame;
  frame.extended = (word0 & kWord0Xtd) != 0;
  frame.id =
      frame.extended ? (word0 & kMaxExtendedId) : ((word0 >> kStandardIdShift) & kMaxStandardId);
  frame.fd = (word1 & kWord1Fdf) != 0;
  element.remote = !frame.fd && (word0 & kWord0Rtr) != 0;
  frame.bit_rate_switch = frame.fd && (word1 & kWord1Brs) != 0;
  frame.length = length_for_dlc(static_cast<uint8_t>((word1 >> kWord1DlcShift) & 0xFu), frame.fd);
  const uint32_t whole = frame.length / 4u;
  for (uint32_t w = 0; w < whole; ++w) {
    const uint32_t v = words[kDataWordsOffset + w];
    uint8_t* b = frame.data + 4 * w;
    b[0] = static_cast<uint8_t>(v);
    b[1] = static_cast<uint8_t>(v >> 8);
    b[2] = static_cast<uint8_t>(v >> 16);
    b[3] = static_cast<uint8_t>(v >> 24);
  }
  for (uint32_t i = 4 * whole; i < frame.length; ++i) {
    frame.data[i] = static_cast<uint8_t>(words[kDataWordsOffset + i / 4] >> (8 * (i % 4)));
  }
  element.timestamp = static_cast<uint16_t>(word1 & kRxWord1TimestampMask);
  element.filter_index = static_cast<uint8_t>((word1 >> kRxWord1FilterIndexShift) & 0x7Fu);
  element.accepted_without_filter = (word1 & kRxWord1Anmf) != 0;
  element.error_passive_sender = (word0 & kWord0Esi) != 0;
  return element;
}

bool encode_standard_filter(FilterType type, FilterAction action, uint32_t id1, uint32_t id2,
                            uint32_t& out) {
  if (id1 > kMaxStandardId || id2 > kMaxStandardId) return false;
  out = (uint32_t{static_cast<uint8_t>(type)} << 30) |
        (uint32_t{static_cast<uint8_t>(action)} << 27) | (id1 << 16) | id2;
  return true;
}

bool encode_extended_filter(FilterType type, FilterAction action, uint32_t id1, uint32_t id2,
                            std::array<uint32_t, 2>& out) {
  if (id1 > kMaxExtendedId || id2 > kMaxExtendedId) return false;
  out[0] = (uint32_t{static_cast<uint8_t>(action)} << 29) | id1;
  out[1] = (uint32_t{static_cast<uint8_t>(type)} << 30) | id2;
  return true;
}

bool standard_filter_matches(uint32_t element, uint32_t id) {
  const auto type = static_cast<FilterType>(element >> 30);
  const uint32_t id1 = (element >> 16) & kMaxStandardId;
  const uint32_t id2 = element & kMaxStandardId;
  switch (type) {
    case FilterType::kRange:
      return id1 <= id && id <= id2;
    case FilterType::kDual:
      return id == id1 || id == id2;
    case FilterType::kClassic:
      return (id & id2) == (id1 & id2);
    case FilterType::kDisabled:
      return false;
  }
  return false;
}

bool standard_filter_accepts(uint32_t element, uint32_t id) {
  const auto action = static_cast<FilterAction>((element >> 27) & 0x7u);
  const bool stores = action == FilterAction::kStoreFifo0 || action == FilterAction::kStoreFifo1 ||
                      action == FilterAction::kSetPriorityStoreFifo0 ||
                      action == FilterAction::kSetPriorityStoreFifo1;
  return stores && standard_filter_matches(element, id);
}

}  // namespace ltp::board::stm32g474::fdcan
