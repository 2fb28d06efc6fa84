// FDCAN message RAM of the STM32G474: its fixed layout and the encoding of its elements
// (RM0440, FDCAN chapter, "Message RAM" and "FDCAN registers": Rx/Tx buffer
// elements, standard and extended message ID filter elements).
//
// Unlike the M_CAN of larger parts, the G4's message RAM layout is not configurable: each FDCAN
// instance owns 212 words at SRAMCAN + 0x350 * instance, always split as below. This file holds
// the pure word-level encoding; the driver (target/fdcan.cpp) only copies words to and from
// the RAM, so every bit placement is tested on the host (tests/board/fdcan_message_ram_test.cpp).
#pragma once

#include <array>
#include <cstdint>

#include "ltp/board/stm32g474/can_frame.hpp"

namespace ltp::board::stm32g474::fdcan {

// ---- layout (byte offsets from the instance's message RAM start) --------------------------

inline constexpr uint32_t kStandardFilterCount = 28;  // 1 word each
inline constexpr uint32_t kExtendedFilterCount = 8;   // 2 words each
inline constexpr uint32_t kRxFifoElements = 3;        // per FIFO, 18 words each
inline constexpr uint32_t kTxEventElements = 3;       // 2 words each
inline constexpr uint32_t kTxBufferElements = 3;      // 18 words each
inline constexpr uint32_t kBufferElementWords = 18;   // 2 header words + 64 data bytes

inline constexpr uint32_t kStandardFilterOffset = 0x000;
inline constexpr uint32_t kExtendedFilterOffset = kStandardFilterOffset + 4 * kStandardFilterCount;
inline constexpr uint32_t kRxFifo0Offset = kExtendedFilterOffset + 8 * kExtendedFilterCount;
inline constexpr uint32_t kRxFifo1Offset =
    kRxFifo0Offset + 4 * kBufferElementWords * kRxFifoElements;
inline constexpr uint32_t kTxEventOffset =
    kRxFifo1Offset + 4 * kBufferElementWords * kRxFifoElements;
inline constexpr uint32_t kTxBufferOffset = kTxEventOffset + 8 * kTxEventElements;
inline constexpr uint32_t kInstanceBytes =
    kTxBufferOffset + 4 * kBufferElementWords * kTxBufferElements;

// The start addresses of RM0440's message RAM figure; the asserts tie the sums to it.
static_assert(kExtendedFilterOffset == 0x070);
static_assert(kRxFifo0Offset == 0x0B0);
static_assert(kRxFifo1Offset == 0x188);
static_assert(kTxEventOffset == 0x260);
static_assert(kTxBufferOffset == 0x278);
static_assert(kInstanceBytes == 0x350);

using BufferElement = std::array<uint32_t, kBufferElementWords>;

// ---- header word bits shared by Rx and Tx elements (word 0 and word 1) ----------------------

inline constexpr uint32_t kWord0Esi = 1u << 31;   // error state indicator
inline constexpr uint32_t kWord0Xtd = 1u << 30;   // extended identifier
inline constexpr uint32_t kWord0Rtr = 1u << 29;   // remote frame
inline constexpr uint32_t kStandardIdShift = 18;  // an 11-bit ID sits in bits 28:18
inline constexpr uint32_t kWord1Fdf = 1u << 21;   // FD format
inline constexpr uint32_t kWord1Brs = 1u << 20;   // bit rate switch
inline constexpr uint32_t kWord1DlcShift = 16;    // DLC in bits 19:16
// Tx word 1 only:
inline constexpr uint32_t kTxWord1Efc = 1u << 23;  // store a Tx event
inline constexpr uint32_t kTxWord1MessageMarkerShift = 24;
// Rx word 1 only:
inline constexpr uint32_t kRxWord1Anmf = 1u << 31;        // accepted without a matching filter
inline constexpr uint32_t kRxWord1FilterIndexShift = 24;  // FIDX, bits 30:24
inline constexpr uint32_t kRxWord1TimestampMask = 0xFFFFu;

enum class EncodeStatus : uint8_t {
  kOk,
  kIdOutOfRange,   // standard ID above 0x7FF or extended above 0x1FFFFFFF
  kLengthTooLong,  // more than 8 bytes classic or 64 bytes FD
  kInvalidFlags,   // BRS without FD
};

// Encodes a frame as a Tx buffer element. An FD length between DLC steps is padded with zero
// bytes up to the step (e.g. 10 bytes are sent as 12). `message_marker` is echoed in the Tx
// event FIFO; events are not requested (EFC clear): the driver counts completions instead.
EncodeStatus encode_tx_element(const CanFrame& frame, uint8_t message_marker, BufferElement& out);

struct RxElement {
  CanFrame frame;
  uint16_t timestamp = 0;                // RXTS: TSCV at start of frame
  uint8_t filter_index = 0;              // FIDX: which filter accepted it (if matched)
  bool accepted_without_filter = false;  // ANMF
  bool error_passive_sender = false;     // ESI
  bool remote = false;                   // RTR of a classic frame (the protocol uses none)
};

// Decodes an Rx buffer element (the words as read from the message RAM).
RxElement decode_rx_element(const BufferElement& words);

// ---- FIFO addressing, as the driver uses it --------------------------------------------------

// Byte offset of element `index` (0..2) of a 3-element FIFO or buffer starting at `base`.
constexpr uint32_t element_offset(uint32_t base, uint32_t index) {
  return base + index * 4 * kBufferElementWords;
}

// Words of an element that carry information for a frame of this DLC: the two header words
// and the data words of the DLC's byte count (the rest of the 18 need not be read or written).
constexpr uint32_t element_words_for_dlc(uint8_t dlc, bool fd_format) {
  return 2 + (uint32_t{length_for_dlc(dlc, fd_format)} + 3) / 4;
}

// ---- acceptance filters -------------------------------------------------------------------

// Filter type, SFT (standard) / EFT (extended).
enum class FilterType : uint8_t {
  kRange = 0,     // id1 <= id <= id2 (extended: after the XIDAM mask)
  kDual = 1,      // id == id1 or id == id2
  kClassic = 2,   // (id & id2) == (id1 & id2): id1 is the filter, id2 the mask
  kDisabled = 3,  // standard only; for extended filters value 3 is "range, XIDAM not applied"
};

// Filter element configuration, SFEC / EFEC.
enum class FilterAction : uint8_t {
  kDisable = 0,
  kStoreFifo0 = 1,
  kStoreFifo1 = 2,
  kReject = 3,
  kSetPriority = 4,
  kSetPriorityStoreFifo0 = 5,
  kSetPriorityStoreFifo1 = 6,
};

// Standard ID filter element (one word): SFT 31:30, SFEC 29:27, SFID1 26:16, SFID2 10:0.
// Returns false (and leaves `out` unchanged) if an ID exceeds 11 bits.
bool encode_standard_filter(FilterType type, FilterAction action, uint32_t id1, uint32_t id2,
                            uint32_t& out);

// Extended ID filter element (two words): F0 = EFEC 31:29, EFID1 28:0; F1 = EFT 31:30,
// EFID2 28:0. Returns false if an ID exceeds 29 bits.
bool encode_extended_filter(FilterType type, FilterAction action, uint32_t id1, uint32_t id2,
                            std::array<uint32_t, 2>& out);

// Whether a standard filter element's type and IDs match `id` (range, dual or mask), whatever
// its action: the hardware's comparison. Disabled elements (SFT 11) match nothing.
bool standard_filter_matches(uint32_t element, uint32_t id);

// Whether a standard filter element on its own stores `id` into a FIFO: it matches and its
// action stores. Used by the tests to check encodings against behaviour rather than only bit
// patterns; a list of elements is evaluated by fdcan_config.hpp's standard_filter_destination.
bool standard_filter_accepts(uint32_t element, uint32_t id);

}  // namespace ltp::board::stm32g474::fdcan
