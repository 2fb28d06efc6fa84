// FDCAN message RAM element encoding against RM0440 (FDCAN chapter) (Tx and Rx buffer elements,
// standard and extended ID filter elements) and the fixed G4 layout.
#include <gtest/gtest.h>

#include "ltp/board/stm32g474/fdcan_message_ram.hpp"

namespace fd = ltp::board::stm32g474::fdcan;
using ltp::board::stm32g474::CanFrame;

namespace {

CanFrame frame_with_bytes(uint32_t id, uint8_t length, bool fd_format) {
  CanFrame f;
  f.id = id;
  f.fd = fd_format;
  f.length = length;
  for (uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<uint8_t>(0xA0 + i);
  return f;
}

}  // namespace

TEST(FdcanMessageRam, LayoutMatchesReferenceManual) {
  EXPECT_EQ(fd::kStandardFilterOffset, 0x000u);
  EXPECT_EQ(fd::kExtendedFilterOffset, 0x070u);
  EXPECT_EQ(fd::kRxFifo0Offset, 0x0B0u);
  EXPECT_EQ(fd::kRxFifo1Offset, 0x188u);
  EXPECT_EQ(fd::kTxEventOffset, 0x260u);
  EXPECT_EQ(fd::kTxBufferOffset, 0x278u);
  EXPECT_EQ(fd::kInstanceBytes, 212u * 4u);
}

TEST(FdcanMessageRam, ClassicStandardFrameHeaderAndData) {
  CanFrame f = frame_with_bytes(0x123, 8, false);
  fd::BufferElement e{};
  ASSERT_EQ(fd::encode_tx_element(f, 0x5A, e), fd::EncodeStatus::kOk);
  EXPECT_EQ(e[0], 0x123u << 18);                // T0: 11-bit ID in 28:18, XTD 0
  EXPECT_EQ(e[1], (0x5Au << 24) | (8u << 16));  // T1: MM, DLC 8, FDF 0, BRS 0, EFC 0
  EXPECT_EQ(e[2], 0xA3A2A1A0u);                 // byte 0 in bits 7:0
  EXPECT_EQ(e[3], 0xA7A6A5A4u);
  EXPECT_EQ(e[4], 0u);
}

TEST(FdcanMessageRam, ExtendedFdFrameWithBitRateSwitch) {
  CanFrame f = frame_with_bytes(0x1ABCDEF0, 64, true);
  f.extended = true;
  f.bit_rate_switch = true;
  fd::BufferElement e{};
  ASSERT_EQ(fd::encode_tx_element(f, 0, e), fd::EncodeStatus::kOk);
  EXPECT_EQ(e[0], (1u << 30) | 0x1ABCDEF0u);
  EXPECT_EQ(e[1], (1u << 21) | (1u << 20) | (15u << 16));
  EXPECT_EQ(e[17], 0xDFDEDDDCu);  // bytes 60..63
}

TEST(FdcanMessageRam, FdLengthBetweenStepsIsPaddedWithZeros) {
  CanFrame f = frame_with_bytes(0x10, 10, true);
  fd::BufferElement e{};
  ASSERT_EQ(fd::encode_tx_element(f, 0, e), fd::EncodeStatus::kOk);
  EXPECT_EQ((e[1] >> 16) & 0xFu, 9u);  // DLC 9 = 12 bytes
  EXPECT_EQ(e[4], 0x0000A9A8u);        // bytes 8, 9, then two padding bytes
  EXPECT_EQ(e[5], 0u);
}

TEST(FdcanMessageRam, RejectsInvalidFrames) {
  fd::BufferElement e{};
  e.fill(0xDEADBEEF);
  CanFrame too_long_classic = frame_with_bytes(0x10, 9, false);
  EXPECT_EQ(fd::encode_tx_element(too_long_classic, 0, e), fd::EncodeStatus::kLengthTooLong);
  CanFrame big_standard = frame_with_bytes(0x800, 1, false);
  EXPECT_EQ(fd::encode_tx_element(big_standard, 0, e), fd::EncodeStatus::kIdOutOfRange);
  CanFrame big_extended = frame_with_bytes(0x20000000, 1, false);
  big_extended.extended = true;
  EXPECT_EQ(fd::encode_tx_element(big_extended, 0, e), fd::EncodeStatus::kIdOutOfRange);
  CanFrame brs_classic = frame_with_bytes(0x10, 1, false);
  brs_classic.bit_rate_switch = true;
  EXPECT_EQ(fd::encode_tx_element(brs_classic, 0, e), fd::EncodeStatus::kInvalidFlags);
  EXPECT_EQ(e[0], 0xDEADBEEFu);  // a refused frame leaves the element untouched
}

TEST(FdcanMessageRam, DecodesRxElementFields) {
  fd::BufferElement w{};
  // R0: ESI, standard ID 0x7FF; R1: ANMF 0, FIDX 5, FDF, BRS, DLC 9 (12 bytes), RXTS 0xBEEF.
  w[0] = (1u << 31) | (0x7FFu << 18);
  w[1] = (5u << 24) | (1u << 21) | (1u << 20) | (9u << 16) | 0xBEEFu;
  w[2] = 0x04030201u;
  w[3] = 0x08070605u;
  w[4] = 0x0C0B0A09u;
  const fd::RxElement r = fd::decode_rx_element(w);
  EXPECT_EQ(r.frame.id, 0x7FFu);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_TRUE(r.frame.fd);
  EXPECT_TRUE(r.frame.bit_rate_switch);
  EXPECT_EQ(r.frame.length, 12);
  for (uint8_t i = 0; i < 12; ++i) EXPECT_EQ(r.frame.data[i], i + 1);
  EXPECT_EQ(r.filter_index, 5);
  EXPECT_EQ(r.timestamp, 0xBEEF);
  EXPECT_TRUE(r.error_passive_sender);
  EXPECT_FALSE(r.accepted_without_filter);
}

TEST(FdcanMessageRam, ClassicDlcAbove8MeansEightBytesAndRtrIsKept) {
  fd::BufferElement w{};
  w[0] = (1u << 29) | (0x42u << 18);
  w[1] = (1u << 31) | (12u << 16);
  const fd::RxElement r = fd::decode_rx_element(w);
  EXPECT_EQ(r.frame.length, 8);
  EXPECT_TRUE(r.remote);
  EXPECT_TRUE(r.accepted_without_filter);
}

TEST(FdcanMessageRam, TxThenRxRoundTripOfEveryLength) {
  for (uint8_t length : {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64}) {
    CanFrame f = frame_with_bytes(0x1234567, length, true);
    f.extended = true;
    fd::BufferElement e{};
    ASSERT_EQ(fd::encode_tx_element(f, 0, e), fd::EncodeStatus::kOk);
    const fd::RxElement r = fd::decode_rx_element(e);  // Rx word 0/1 share the Tx bit placement
    EXPECT_EQ(r.frame.id, f.id);
    EXPECT_TRUE(r.frame.extended);
    ASSERT_EQ(r.frame.length, length);
    for (uint8_t i = 0; i < length; ++i) EXPECT_EQ(r.frame.data[i], f.data[i]);
  }
}

TEST(FdcanFilters, StandardElementBitPlacement) {
  uint32_t element = 0;
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kClassic, fd::FilterAction::kStoreFifo0,
                                         0x120, 0x7F0, element));
  // SFT 10b in 31:30, SFEC 001b in 29:27, SFID1 in 26:16, SFID2 in 10:0.
  EXPECT_EQ(element, (2u << 30) | (1u << 27) | (0x120u << 16) | 0x7F0u);
  EXPECT_FALSE(fd::encode_standard_filter(fd::FilterType::kDual, fd::FilterAction::kStoreFifo0,
                                          0x800, 0, element));
}

TEST(FdcanFilters, StandardElementAcceptsWhatItShould) {
  uint32_t mask_filter = 0;
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kClassic, fd::FilterAction::kStoreFifo0,
                                         0x120, 0x7F0, mask_filter));
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    EXPECT_EQ(fd::standard_filter_accepts(mask_filter, id), (id & 0x7F0) == 0x120) << id;
  }
  uint32_t range = 0;
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kRange, fd::FilterAction::kStoreFifo1,
                                         0x300, 0x30F, range));
  EXPECT_TRUE(fd::standard_filter_accepts(range, 0x300));
  EXPECT_TRUE(fd::standard_filter_accepts(range, 0x30F));
  EXPECT_FALSE(fd::standard_filter_accepts(range, 0x310));
  uint32_t rejecting = 0;
  ASSERT_TRUE(fd::encode_standard_filter(fd::FilterType::kDual, fd::FilterAction::kReject, 0x300,
                                         0x301, rejecting));
  EXPECT_FALSE(fd::standard_filter_accepts(rejecting, 0x300));
}

TEST(FdcanFilters, ExtendedElementBitPlacement) {
  std::array<uint32_t, 2> element{};
  ASSERT_TRUE(fd::encode_extended_filter(fd::FilterType::kDual, fd::FilterAction::kStoreFifo1,
                                         0x1FFFFFFF, 0x00000001, element));
  EXPECT_EQ(element[0], (2u << 29) | 0x1FFFFFFFu);  // EFEC 010b in 31:29, EFID1 28:0
  EXPECT_EQ(element[1], (1u << 30) | 0x1u);         // EFT 01b in 31:30, EFID2 28:0
  EXPECT_FALSE(fd::encode_extended_filter(fd::FilterType::kDual, fd::FilterAction::kStoreFifo1,
                                          0x20000000, 0, element));
}

TEST(CanDlc, LengthCodesOfIso11898) {
  using ltp::board::stm32g474::dlc_for_length;
  using ltp::board::stm32g474::length_for_dlc;
  EXPECT_EQ(dlc_for_length(8), 8);
  EXPECT_EQ(dlc_for_length(9), 9);
  EXPECT_EQ(dlc_for_length(12), 9);
  EXPECT_EQ(dlc_for_length(13), 10);
  EXPECT_EQ(dlc_for_length(33), 14);
  EXPECT_EQ(dlc_for_length(64), 15);
  EXPECT_EQ(dlc_for_length(65), 0xFF);
  for (uint8_t dlc = 0; dlc < 16; ++dlc) {
    EXPECT_EQ(dlc_for_length(length_for_dlc(dlc, true)), dlc);
  }
}

TEST(FdcanMessageRam, ElementAddressingOfTheFifos) {
  EXPECT_EQ(fd::element_offset(fd::kRxFifo0Offset, 0), 0x0B0u);
  EXPECT_EQ(fd::element_offset(fd::kRxFifo0Offset, 2), 0x0B0u + 2 * 72);
  EXPECT_EQ(fd::element_offset(fd::kRxFifo0Offset, 3),
            fd::kRxFifo1Offset);  // the next FIFO starts there
  EXPECT_EQ(fd::element_offset(fd::kTxBufferOffset, 2) + 72, fd::kInstanceBytes);
  EXPECT_EQ(fd::element_words_for_dlc(0, false), 2u);
  EXPECT_EQ(fd::element_words_for_dlc(8, false), 4u);
  EXPECT_EQ(fd::element_words_for_dlc(15, false), 4u);  // classic DLC > 8 is 8 bytes
  EXPECT_EQ(fd::element_words_for_dlc(9, true), 5u);    // 12 bytes
  EXPECT_EQ(fd::element_words_for_dlc(15, true), 18u);  // 64 bytes: the whole element
}

// The driver reads only the words element_words_for_dlc names (and writes only those): a frame
// decoded from that partial copy, with garbage in the unread words, equals the full decode.
TEST(FdcanMessageRam, PartialElementAccessCarriesTheWholeFrame) {
  for (uint8_t length : {0, 1, 3, 5, 8, 12, 16, 20, 24, 32, 48, 64}) {
    for (const bool fd_format : {false, true}) {
      if (!fd_format && length > 8) continue;
      CanFrame f = frame_with_bytes(0x2A5, length, fd_format);
      f.bit_rate_switch = fd_format;
      fd::BufferElement full{};
      ASSERT_EQ(fd::encode_tx_element(f, 7, full), fd::EncodeStatus::kOk);
      fd::BufferElement partial{};
      partial.fill(0xA5A5A5A5u);
      const uint32_t words =
          fd::element_words_for_dlc(static_cast<uint8_t>((full[1] >> 16) & 0xF), fd_format);
      for (uint32_t i = 0; i < words; ++i) partial[i] = full[i];
      const fd::RxElement a = fd::decode_rx_element(full);
      const fd::RxElement b = fd::decode_rx_element(partial);
      ASSERT_EQ(a.frame.length, length);
      ASSERT_EQ(b.frame.length, length);
      for (uint8_t i = 0; i < length; ++i) ASSERT_EQ(b.frame.data[i], f.data[i]) << int{length};
    }
  }
}
