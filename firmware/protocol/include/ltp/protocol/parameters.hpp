// Reading and writing a joint's whole parameter block over CAN.
//
// The block is opaque here: the joint module defines its content (a versioned serialization of
// its parameters, at most kMaxParameterBlockBytes) and validates it. The protocol moves it in
// 5-byte chunks in 8-byte frames (the same on classic and FD buses), protects it with a CRC-32
// (IEEE 802.3) over the whole block, and answers every request with a status:
//
//   host -> joint 0x300+j   [op, 0, chunk index, 5 data bytes]     write_begin: [op, 0, len u16,
// crc u32]
//   joint -> host 0x380+j   [op, status, chunk index, 5 data bytes] read_begin answer: [op, status,
// len u16, crc u32]
//                           write_commit answer: [op, status, module error i16, 0...]
//
// A write is begin(length, crc), chunks 0..n-1 in order, commit: the joint checks length and
// CRC, then hands the block to the module, which applies it or returns its own error number
// (carried back as rejected_by_module). A read is begin (the joint serializes its block and
// answers length and CRC), then chunks by index; the host checks the CRC.
#pragma once

#include <cstdint>

#include "ltp/crc/crc32.hpp"
#include "ltp/protocol/fields.hpp"
#include "ltp/protocol/frame.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::protocol {

inline constexpr uint16_t kMaxParameterBlockBytes = 256;
inline constexpr uint8_t kParameterChunkBytes = 5;
inline constexpr uint8_t kParameterFrameBytes = 8;

enum class ParameterOp : uint8_t {
  write_begin = 1,
  write_chunk,
  write_commit,
  read_begin,
  read_chunk,
  abort
};

enum class ParameterStatus : uint8_t {
  ok,
  bad_length,          // zero, above the maximum, or not what begin announced
  bad_crc,             // the block's CRC-32 differs from the announced one
  bad_sequence,        // chunk out of order, or no transfer in progress
  rejected_by_module,  // the module refused the block; module_error says why
  not_allowed,         // the joint's mode does not allow a write now
  bad_request,         // a malformed request frame
};
inline constexpr uint8_t kParameterStatusCount = 7;

const char* to_string(ParameterStatus status);

// Signal tables of the request and response frames (codec and DBC). The op byte multiplexes
// the rest: length and CRC (write_begin request, read_begin response), the module's error
// (write_commit response), or a chunk index and five data bytes (the other ops).
inline constexpr SignalSpec kParameterOp{"op", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kParameterStatusSignal{"status", "", 8,    8,
                                                   false,    0,  false};  // 0 in requests
inline constexpr SignalSpec kParameterLength{"block_length", "byte", 16, 16, false, 0, false};
inline constexpr SignalSpec kParameterCrc{"block_crc", "", 32, 32, false, 0, false};
inline constexpr SignalSpec kParameterModuleError{"module_error", "", 16, 16, true, 0, false};
inline constexpr SignalSpec kParameterChunkIndex{"chunk_index", "", 16, 8, false, 0, false};
inline constexpr SignalSpec kParameterData[] = {{"data0", "", 24, 8, false, 0, false},
                                                {"data1", "", 32, 8, false, 0, false},
                                                {"data2", "", 40, 8, false, 0, false},
                                                {"data3", "", 48, 8, false, 0, false},
                                                {"data4", "", 56, 8, false, 0, false}};

struct ParameterRequest {
  uint8_t joint = 1;
  ParameterOp op = ParameterOp::abort;
  uint16_t block_length = 0;                // write_begin
  uint32_t block_crc = 0;                   // write_begin
  uint8_t chunk_index = 0;                  // write_chunk, read_chunk
  uint8_t data[kParameterChunkBytes] = {};  // write_chunk
};

struct ParameterResponse {
  uint8_t joint = 1;
  ParameterOp op = ParameterOp::abort;
  ParameterStatus status = ParameterStatus::ok;
  uint16_t block_length = 0;                // read_begin
  uint32_t block_crc = 0;                   // read_begin
  int16_t module_error = 0;                 // write_commit rejected_by_module
  uint8_t chunk_index = 0;                  // write_chunk, read_chunk
  uint8_t data[kParameterChunkBytes] = {};  // read_chunk
};

CanFrame encode(Profile profile, const ParameterRequest& m);
CanFrame encode(Profile profile, const ParameterResponse& m);
DecodeStatus decode(const CanFrame& f, ParameterRequest& out);
DecodeStatus decode(const CanFrame& f, ParameterResponse& out);

// What the joint module lends the server: its block serializer, and its validator that applies
// a block or returns a non-zero error number; whether its mode allows a write now.
struct ParameterBlockAccess {
  void* context = nullptr;
  uint16_t (*serialize)(void* context, uint8_t* out, uint16_t capacity) = nullptr;
  int16_t (*validate_and_apply)(void* context, const uint8_t* block, uint16_t length) = nullptr;
  bool (*write_allowed)(void* context) = nullptr;
};

// The joint side of a transfer: one at a time, static storage.
class ParameterServer {
 public:
  explicit ParameterServer(ParameterBlockAccess access) : access_(access) {}
  // The answer to one request addressed to this joint.
  ParameterResponse handle(const ParameterRequest& request);

 private:
  enum class State : uint8_t { idle, writing, read_ready };
  ParameterResponse reply(const ParameterRequest& request, ParameterStatus status) const;

  ParameterBlockAccess access_;
  State state_ = State::idle;
  uint8_t block_[kMaxParameterBlockBytes] = {};
  uint16_t length_ = 0;
  uint32_t crc_ = 0;
  uint16_t received_ = 0;
  uint8_t next_chunk_ = 0;
};

// Number of chunks a block of `length` bytes needs.
constexpr uint8_t parameter_chunk_count(uint16_t length) {
  return static_cast<uint8_t>((length + kParameterChunkBytes - 1) / kParameterChunkBytes);
}

}  // namespace ltp::protocol
