// The project's one CRC-8: SAE J1850 (polynomial 0x1D, init and final XOR 0xFF, not reflected),
// the CRC of AUTOSAR's E2E profile 1, used to protect the mode command on the bus against stray
// and random frames (docs/protocol.md, "Mode command"). Check value: crc8("123456789") = 0x4B.
// Bitwise, no table: it runs over a few bytes per mode command, which is aperiodic.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ltp::crc {

uint8_t crc8_sae_j1850(const uint8_t* bytes, size_t count);

}  // namespace ltp::crc
