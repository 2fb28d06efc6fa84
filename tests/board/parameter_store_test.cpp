// The two-copy parameter store on a RAM-backed fake of the STM32G474's flash (2 KiB pages,
// 64-bit programming of erased double words only, erase to 0xFF), including power loss at
// every step of a save.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "ltp/board/stm32g474/parameter_store.hpp"
#include "ltp/crc/crc32.hpp"

namespace bs = ltp::board::stm32g474;

namespace {

constexpr uint32_t kBase = 0x0807F000;  // the last two pages of bank 2, as on the board

// RAM-backed flash with the G4's rules: a double word can be programmed only when erased (else
// PROGERR); erase sets a page to 0xFF. Power loss: after `operations_before_power_loss`
// completed operations, the next one is interrupted (a program leaves garbage in its double
// word, an erase damages the page past its header) and every later operation fails.
class FakeFlash {
 public:
  static constexpr uint32_t kPageBytes = 2048;

  FakeFlash() { memory_.fill(0xFF); }

  bool erase_page(uint32_t page_address) {
    const uint32_t offset = page_address - kBase;
    if (offset % kPageBytes != 0 || offset >= memory_.size()) return false;
    if (!operation_allowed()) {
      // Interrupted erase: the header survives, the payload from byte 32 on reads erased, so
      // only the CRC can tell the record is damaged.
      if (interrupting_) std::memset(&memory_[offset + 32], 0xFF, kPageBytes - 32);
      return false;
    }
    std::memset(&memory_[offset], 0xFF, kPageBytes);
    return true;
  }

  bool program_double_word(uint32_t address, uint64_t value) {
    const uint32_t offset = address - kBase;
    if (offset % 8 != 0 || offset + 8 > memory_.size()) return false;
    for (uint32_t i = 0; i < 8; ++i) {
      if (memory_[offset + i] != 0xFF) {
        programmed_non_erased_ = true;
        return false;
      }
    }
    if (!operation_allowed()) {
      if (interrupting_) {
        const uint64_t garbage = value ^ 0x5A5A00FF00FF5A5Aull;
        std::memcpy(&memory_[offset], &garbage, 8);
      }
      return false;
    }
    std::memcpy(&memory_[offset], &value, 8);
    return true;
  }

  void read(uint32_t address, uint8_t* out, uint32_t bytes) const {
    std::memcpy(out, &memory_[address - kBase], bytes);
  }

  void power_loss_after(uint32_t operations) {
    budget_ = operations;
    limited_ = true;
  }
  void power_restored() { limited_ = false; }
  uint32_t operations() const { return operations_; }
  bool programmed_non_erased() const { return programmed_non_erased_; }
  void flip_bit(uint32_t address, int bit) {
    memory_[address - kBase] ^= static_cast<uint8_t>(1u << bit);
  }

 private:
  bool operation_allowed() {
    interrupting_ = false;
    if (limited_) {
      if (budget_ == 0) {
        interrupting_ = !powered_off_;
        powered_off_ = true;
        return false;
      }
      --budget_;
    }
    powered_off_ = false;
    ++operations_;
    return true;
  }

  std::array<uint8_t, 2 * kPageBytes> memory_{};
  uint32_t budget_ = 0;
  bool limited_ = false;
  bool interrupting_ = false;
  bool powered_off_ = false;
  uint32_t operations_ = 0;
  bool programmed_non_erased_ = false;
};

using Store = bs::ParameterStore<FakeFlash>;

struct Parameters {
  uint32_t node_id;
  int32_t gains[5];
  uint8_t name[17];  // 41 bytes (44 with padding): the last double word is partial
};

Parameters make(uint32_t seed) {
  Parameters p{};
  p.node_id = seed;
  for (int i = 0; i < 5; ++i)
    p.gains[i] = static_cast<int32_t>(seed * 1000 + static_cast<uint32_t>(i));
  for (int i = 0; i < 17; ++i) p.name[i] = static_cast<uint8_t>(seed + static_cast<uint32_t>(i));
  return p;
}

bool same(const Parameters& a, const Parameters& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

const uint8_t* bytes(const Parameters& p) {
  return reinterpret_cast<const uint8_t*>(&p);
}
uint8_t* bytes(Parameters& p) {
  return reinterpret_cast<uint8_t*>(&p);
}
constexpr uint16_t kSize = sizeof(Parameters);

}  // namespace

TEST(Crc32, CheckValueAndIncrementalUpdate) {
  const char* text = "123456789";
  EXPECT_EQ(ltp::crc::crc32(reinterpret_cast<const uint8_t*>(text), 9), 0xCBF43926u);
  uint32_t state =
      ltp::crc::crc32_update(ltp::crc::kCrc32Init, reinterpret_cast<const uint8_t*>(text), 4);
  state = ltp::crc::crc32_update(state, reinterpret_cast<const uint8_t*>(text) + 4, 5);
  EXPECT_EQ(ltp::crc::crc32_finish(state), 0xCBF43926u);
  EXPECT_EQ(ltp::crc::crc32(nullptr, 0), 0u);
}

TEST(ParameterStore, BlankFlashHasNoValidCopyAndKeepsDefaults) {
  FakeFlash flash;
  Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  Parameters p = make(7);
  EXPECT_EQ(store.load(bytes(p), kSize), bs::LoadStatus::kNoValidCopy);
  EXPECT_TRUE(same(p, make(7)));
}

TEST(ParameterStore, SaveThenLoadAlternatesPagesAndKeepsNewest) {
  FakeFlash flash;
  Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  for (uint32_t g = 0; g < 5; ++g) {
    ASSERT_EQ(store.save(bytes(make(g)), kSize), bs::SaveStatus::kSaved);
    Store reboot(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
    Parameters p{};
    ASSERT_EQ(reboot.load(bytes(p), kSize), bs::LoadStatus::kLoaded);
    EXPECT_TRUE(same(p, make(g)));
    EXPECT_EQ(reboot.generation(), g);
  }
  EXPECT_FALSE(flash.programmed_non_erased());
}

TEST(ParameterStore, OtherVersionOrSizeIsNotLoaded) {
  FakeFlash flash;
  Store v1(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  ASSERT_EQ(v1.save(bytes(make(3)), kSize), bs::SaveStatus::kSaved);
  Store v2(flash, kBase, kBase + FakeFlash::kPageBytes, 2);
  Parameters p{};
  EXPECT_EQ(v2.load(bytes(p), kSize), bs::LoadStatus::kNoValidCopy);
  EXPECT_EQ(v1.load(bytes(p), kSize - 1), bs::LoadStatus::kNoValidCopy);
}

TEST(ParameterStore, CorruptedCopyFallsBackToTheOther) {
  FakeFlash flash;
  Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  ASSERT_EQ(store.save(bytes(make(1)), kSize), bs::SaveStatus::kSaved);  // page A
  ASSERT_EQ(store.save(bytes(make(2)), kSize), bs::SaveStatus::kSaved);  // page B
  flash.flip_bit(kBase + FakeFlash::kPageBytes + bs::kRecordHeaderBytes + 5, 3);
  Store reboot(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  Parameters p{};
  ASSERT_EQ(reboot.load(bytes(p), kSize), bs::LoadStatus::kLoaded);
  EXPECT_TRUE(same(p, make(1)));
}

TEST(ParameterStore, TooLargePayloadIsRefusedWithoutTouchingFlash) {
  FakeFlash flash;
  Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  std::vector<uint8_t> big(Store::max_payload_bytes() + 1, 0x11);
  EXPECT_EQ(store.save(big.data(), static_cast<uint16_t>(big.size())), bs::SaveStatus::kTooLarge);
  EXPECT_EQ(flash.operations(), 0u);
}

// Power lost at every operation of a save (the erase, each payload double word, both header
// double words), from every starting state: after the reboot the store loads either the old
// block or the new one, exactly, and the next save works.
TEST(ParameterStore, PowerLossAtEveryStepOfASaveNeverLosesTheLastGoodBlock) {
  const uint32_t operations_per_save = 1 + (kSize + 7) / 8 + 2;
  for (uint32_t earlier_saves = 0; earlier_saves <= 3; ++earlier_saves) {
    for (uint32_t cut = 0; cut <= operations_per_save; ++cut) {
      FakeFlash flash;
      Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
      for (uint32_t g = 0; g < earlier_saves; ++g) {
        ASSERT_EQ(store.save(bytes(make(100 + g)), kSize), bs::SaveStatus::kSaved);
      }
      flash.power_loss_after(cut);
      const bs::SaveStatus status = store.save(bytes(make(200)), kSize);
      EXPECT_EQ(status == bs::SaveStatus::kSaved, cut == operations_per_save) << cut;
      flash.power_restored();

      Store reboot(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
      Parameters p = make(999);
      const bs::LoadStatus loaded = reboot.load(bytes(p), kSize);
      if (cut == operations_per_save) {
        ASSERT_EQ(loaded, bs::LoadStatus::kLoaded);
        EXPECT_TRUE(same(p, make(200)));
      } else if (earlier_saves == 0) {
        EXPECT_EQ(loaded, bs::LoadStatus::kNoValidCopy) << cut;
        EXPECT_TRUE(same(p, make(999)));  // defaults untouched
      } else {
        ASSERT_EQ(loaded, bs::LoadStatus::kLoaded) << "saves " << earlier_saves << " cut " << cut;
        EXPECT_TRUE(same(p, make(100 + earlier_saves - 1))) << cut;
      }
      ASSERT_EQ(reboot.save(bytes(make(300)), kSize), bs::SaveStatus::kSaved) << cut;
      Store again(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
      ASSERT_EQ(again.load(bytes(p), kSize), bs::LoadStatus::kLoaded);
      EXPECT_TRUE(same(p, make(300)));
      EXPECT_FALSE(flash.programmed_non_erased());
    }
  }
}

TEST(ParameterStore, GenerationCounterWrapsWithoutLosingOrder) {
  FakeFlash flash;
  Store store(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  // Forge a record of generation 0xFFFFFFFE in page A by hand, the CRC computed as the store
  // does, then save twice: 0xFFFFFFFE -> 0 (skipping the erased value) -> 1.
  const Parameters old = make(5);
  const uint32_t header[3] = {bs::kParameterMagic, 1u | (uint32_t{kSize} << 16), 0xFFFFFFFEu};
  uint32_t crc =
      ltp::crc::crc32_update(ltp::crc::kCrc32Init, reinterpret_cast<const uint8_t*>(header), 12);
  crc = ltp::crc::crc32_finish(ltp::crc::crc32_update(crc, bytes(old), kSize));
  ASSERT_TRUE(flash.program_double_word(kBase, uint64_t{header[0]} | (uint64_t{header[1]} << 32)));
  ASSERT_TRUE(flash.program_double_word(kBase + 8, uint64_t{header[2]} | (uint64_t{crc} << 32)));
  for (uint32_t offset = 0; offset < kSize; offset += 8) {
    uint64_t dword = 0;
    std::memcpy(&dword, bytes(old) + offset, kSize - offset < 8 ? kSize - offset : 8);
    ASSERT_TRUE(flash.program_double_word(kBase + 16 + offset, dword));
  }
  Parameters p{};
  ASSERT_EQ(store.load(bytes(p), kSize), bs::LoadStatus::kLoaded);
  EXPECT_EQ(store.generation(), 0xFFFFFFFEu);
  ASSERT_EQ(store.save(bytes(make(6)), kSize), bs::SaveStatus::kSaved);
  EXPECT_EQ(store.generation(), 0u);
  Store reboot(flash, kBase, kBase + FakeFlash::kPageBytes, 1);
  ASSERT_EQ(reboot.load(bytes(p), kSize), bs::LoadStatus::kLoaded);
  EXPECT_TRUE(same(p, make(6)));  // 0 is newer than 0xFFFFFFFE
}
