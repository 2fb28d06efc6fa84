// The parameter block in flash, stored twice so that a power loss during a save never loses
// the last good block (and never bricks the board: with no valid copy it boots on defaults).
//
// Two flash pages hold one record each:
//   offset 0   magic u32 | format version u16 | payload bytes u16
//   offset 8   generation u32 | CRC-32 u32        <- the commit double word, programmed last
//   offset 16  payload, zero-padded to whole double words
// A record is valid when the magic, version and size match, the generation is not the erased
// value 0xFFFFFFFF and the CRC (over bytes 0..7, the generation and the payload) matches.
// Load takes the valid record with the newer generation (serial-number comparison, so the
// counter may wrap). Save writes generation + 1 into the *other* page: erase, payload, the first
// header double word, then the commit double word. Until the commit is programmed that page
// reads as "generation 0xFFFFFFFF" or fails its CRC, and the page holding the previous record
// is never touched, so an interruption at any point leaves the old block loadable.
//
// Flash is a template parameter with this interface (target/flash.hpp on the board, a
// RAM-backed fake with power-loss injection in tests/board/):
//   static constexpr uint32_t kPageBytes;
//   bool erase_page(uint32_t page_address);
//   bool program_double_word(uint32_t address, uint64_t value);  // 8-aligned, erased target
//   void read(uint32_t address, uint8_t* out, uint32_t bytes) const;
#pragma once

#include <array>
#include <cstdint>

#include "ltp/crc/crc32.hpp"

namespace ltp::board::stm32g474 {

inline constexpr uint32_t kParameterMagic = 0x5050544Cu;  // "LTPP" in memory order
inline constexpr uint32_t kRecordHeaderBytes = 16;
inline constexpr uint32_t kErasedWord = 0xFFFFFFFFu;

enum class LoadStatus : uint8_t {
  kLoaded,       // the newest valid record was copied out
  kNoValidCopy,  // neither page holds a valid record of this version and size: use defaults
};

enum class SaveStatus : uint8_t {
  kSaved,
  kTooLarge,    // payload does not fit a page
  kFlashError,  // erase or program reported an error; the previous record is still intact
};

template <class Flash>
class ParameterStore {
 public:
  // page_address_a/b: the two pages' start addresses (distinct, page-aligned).
  ParameterStore(Flash& flash, uint32_t page_address_a, uint32_t page_address_b,
                 uint16_t format_version)
      : flash_(flash), pages_{page_address_a, page_address_b}, format_version_(format_version) {}

  static constexpr uint32_t max_payload_bytes() { return Flash::kPageBytes - kRecordHeaderBytes; }

  // Copies the newest valid record of exactly `bytes` bytes into `out`; on kNoValidCopy `out`
  // is left untouched (the caller's defaults stay).
  LoadStatus load(uint8_t* out, uint16_t bytes) {
    scan(bytes);
    if (newest_ < 0) return LoadStatus::kNoValidCopy;
    flash_.read(pages_[static_cast<uint32_t>(newest_)] + kRecordHeaderBytes, out, bytes);
    return LoadStatus::kLoaded;
  }

  SaveStatus save(const uint8_t* payload, uint16_t bytes) {
    if (bytes > max_payload_bytes()) return SaveStatus::kTooLarge;
    scan(bytes);
    const uint32_t target = newest_ == 0 ? 1u : 0u;
    const uint32_t generation = newest_ < 0 ? 0u : next_generation(generation_);
    const uint32_t page = pages_[target];

    if (!flash_.erase_page(page)) return SaveStatus::kFlashError;
    for (uint32_t offset = 0; offset < bytes; offset += 8) {
      uint64_t dword = 0;
      for (uint32_t i = 0; i < 8 && offset + i < bytes; ++i) {
        dword |= uint64_t{payload[offset + i]} << (8 * i);
      }
      if (!flash_.program_double_word(page + kRecordHeaderBytes + offset, dword)) {
        return SaveStatus::kFlashError;
      }
    }
    const uint32_t header_word0 = kParameterMagic;
    const uint32_t header_word1 = uint32_t{format_version_} | (uint32_t{bytes} << 16);
    uint32_t crc =
        crc::crc32_update(crc::kCrc32Init, reinterpret_cast<const uint8_t*>(&header_word0), 4);
    crc = crc::crc32_update(crc, reinterpret_cast<const uint8_t*>(&header_word1), 4);
    crc = crc::crc32_update(crc, reinterpret_cast<const uint8_t*>(&generation), 4);
    crc = crc::crc32_finish(crc::crc32_update(crc, payload, bytes));
    if (!flash_.program_double_word(page,
                                    uint64_t{header_word0} | (uint64_t{header_word1} << 32))) {
      return SaveStatus::kFlashError;
    }
    if (!flash_.program_double_word(page + 8, uint64_t{generation} | (uint64_t{crc} << 32))) {
      return SaveStatus::kFlashError;
    }
    newest_ = static_cast<int32_t>(target);
    generation_ = generation;
    return SaveStatus::kSaved;
  }

  // Generation of the record the last load() or save() found or wrote (valid after kLoaded or
  // kSaved).
  uint32_t generation() const { return generation_; }

 private:
  // 0xFFFFFFFF is the erased pattern and never a generation.
  static uint32_t next_generation(uint32_t g) { return g + 1 == kErasedWord ? 0 : g + 1; }

  // Validates both pages; newest_ becomes the index of the newer valid one, or -1.
  void scan(uint16_t bytes) {
    newest_ = -1;
    for (uint32_t index = 0; index < 2; ++index) {
      uint32_t generation = 0;
      if (!record_valid(pages_[index], bytes, generation)) continue;
      // Serial-number order: b is newer than a if (b - a) mod 2^32 is in (0, 2^31).
      if (newest_ < 0 || static_cast<int32_t>(generation - generation_) > 0) {
        newest_ = static_cast<int32_t>(index);
        generation_ = generation;
      }
    }
  }

  bool record_valid(uint32_t page, uint16_t bytes, uint32_t& generation_out) const {
    if (bytes > max_payload_bytes()) return false;
    std::array<uint32_t, 4> header{};
    flash_.read(page, reinterpret_cast<uint8_t*>(header.data()), kRecordHeaderBytes);
    if (header[0] != kParameterMagic) return false;
    if (header[1] != (uint32_t{format_version_} | (uint32_t{bytes} << 16))) return false;
    if (header[2] == kErasedWord) return false;
    uint32_t crc =
        crc::crc32_update(crc::kCrc32Init, reinterpret_cast<const uint8_t*>(header.data()), 12);
    // The payload is checked in chunks: no buffer of page size on the stack.
    std::array<uint8_t, 64> chunk{};
    for (uint32_t offset = 0; offset < bytes; offset += chunk.size()) {
      const uint32_t n = bytes - offset < chunk.size() ? bytes - offset : uint32_t{chunk.size()};
      flash_.read(page + kRecordHeaderBytes + offset, chunk.data(), n);
      crc = crc::crc32_update(crc, chunk.data(), n);
    }
    if (crc::crc32_finish(crc) != header[3]) return false;
    generation_out = header[2];
    return true;
  }

  Flash& flash_;
  uint32_t pages_[2];
  uint16_t format_version_;
  int32_t newest_ = -1;
  uint32_t generation_ = 0;
};

}  // namespace ltp::board::stm32g474
