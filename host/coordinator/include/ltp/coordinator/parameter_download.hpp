// Writing a joint's whole parameter block over CAN, and proving the board runs it: the host's
// side of the chunked, CRC-checked transfer of firmware/protocol parameters.hpp (whose joint
// side, the ParameterServer, every JointNode runs).
//
//   write_begin(length, crc) -> chunks 0..n-1 -> write_commit   (the board validates and loads)
//   read_begin                                                  (the board serializes what it runs)
//   if its length and CRC differ from the block sent: read every chunk back and name the
//   first field that differs.
//
// One request outstanding at a time; the caller sends next_request(), hands every response
// from the joint to on_response() and, when no answer comes, calls on_timeout() (the request
// is repeated up to kMaxRetries times, then the download fails). A joint that is not in off or
// safe stop refuses the write (not_allowed); a block the firmware rejects comes back with the
// firmware's ParameterError, named. Never throws; the outcome is state() and error().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ltp/joint/parameters.hpp"
#include "ltp/protocol/frame.hpp"
#include "ltp/protocol/parameters.hpp"

namespace ltp::coordinator {

class ParameterDownload {
 public:
  enum class State { checking, writing, verifying, reading_back, verified, failed };
  static constexpr int kMaxRetries = 3;
  // write: write the block, then verify it. check_first: ask the board for its block's length
  // and CRC first and write only if they differ (a board that already runs the block, from its
  // flash or an earlier download, is verified with one request and nothing is written).
  enum class Start { write, check_first };

  // joint: the CAN joint number (1..14); block: what the board is to run.
  ParameterDownload(uint8_t joint, const joint::JointParameters& block, protocol::Profile profile,
                    Start start = Start::write);

  // The request due now, or nothing (waiting for an answer, or finished).
  std::optional<protocol::CanFrame> next_request();
  // A response frame from the bus: ignored unless it is this joint's answer to the request
  // outstanding (anything else, a stale or duplicated answer, changes nothing).
  void on_response(const protocol::ParameterResponse& response);
  // No answer within the caller's timeout: repeat the request, or fail after kMaxRetries.
  void on_timeout();

  State state() const { return state_; }
  bool finished() const { return state_ == State::verified || state_ == State::failed; }
  // Whether a write was sent (false: the board already ran the block, or the download failed
  // before writing).
  bool wrote() const { return wrote_; }
  // Why it failed, naming the joint and, where the board said or the read-back shows, the field.
  const std::string& error() const { return error_; }
  uint8_t joint() const { return joint_; }
  uint32_t block_crc() const { return crc_; }
  // What the board runs, as read back when it differed from the block written (empty if it
  // did not differ or was never read back), and the block written.
  const std::vector<uint8_t>& board_block() const { return read_back_; }
  const std::vector<uint8_t>& sent_block() const { return block_; }

 private:
  protocol::ParameterRequest write_begin() const;  // begin(length, CRC) of the block
  void send(protocol::ParameterRequest request);
  void fail(const std::string& why);
  void finish_read_back();

  uint8_t joint_;
  protocol::Profile profile_;
  std::vector<uint8_t> block_;
  uint32_t crc_ = 0;
  uint8_t chunks_ = 0;
  State state_ = State::writing;
  bool wrote_ = false;
  std::string error_;
  protocol::ParameterRequest pending_{};  // the request outstanding
  bool awaiting_ = false;                 // pending_ sent, no answer yet
  bool due_ = true;                       // pending_ to be (re)sent by next_request()
  int retries_ = 0;
  std::vector<uint8_t> read_back_;
  uint16_t read_back_length_ = 0;
};

// The name of the first field in which two serialized blocks of this firmware's format differ,
// or an empty string if they are equal (both must have the current length).
std::string first_differing_field(const uint8_t* a, const uint8_t* b, std::size_t length);

// Every field in which a board's block differs from the designed one, with both values in the
// field's unit (a Q field as its real value, a count or an enum as the integer): what
// `ltp params diff` prints. Both blocks must have the current length and format.
struct FieldDifference {
  std::string field;
  double designed = 0.0;
  double board = 0.0;
};
std::vector<FieldDifference> differing_fields(const uint8_t* designed, const uint8_t* board,
                                              std::size_t length);

}  // namespace ltp::coordinator
