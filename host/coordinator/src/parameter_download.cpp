#include "ltp/coordinator/parameter_download.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "ltp/crc/crc32.hpp"

namespace ltp::coordinator {
namespace {

std::string joint_name(uint8_t joint) {
  return "joint " + std::to_string(joint);
}

}  // namespace

std::string first_differing_field(const uint8_t* a, const uint8_t* b, std::size_t length) {
  if (length != joint::kParameterBlockBytes) return "the block's length";
  if (std::memcmp(a, b, 4) != 0) return "the block's header (format version)";
  for (std::size_t i = 0; i < joint::kParameterFieldCount; ++i) {
    const std::size_t at = 4 + 4 * i;
    if (std::memcmp(a + at, b + at, 4) != 0) {
      return joint::parameter_error_name(static_cast<joint::ParameterError>(i + 1));
    }
  }
  return "";
}

namespace {

uint32_t field_bits(const uint8_t* block, std::size_t index) {
  const uint8_t* p = block + 4 + 4 * index;
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

// A field's 4 bytes as a number in its unit, by the field's own type.
template <class T>
double field_value(uint32_t bits) {
  if constexpr (requires { T::kFracBits; }) {
    return std::ldexp(static_cast<double>(static_cast<int32_t>(bits)), -T::kFracBits);
  } else if constexpr (std::is_enum_v<T> || std::is_unsigned_v<T>) {
    return static_cast<double>(bits);
  } else {
    return static_cast<double>(static_cast<int32_t>(bits));
  }
}

}  // namespace

std::vector<FieldDifference> differing_fields(const uint8_t* designed, const uint8_t* board,
                                              std::size_t length) {
  std::vector<FieldDifference> out;
  if (length != joint::kParameterBlockBytes) return out;
  std::size_t index = 0;
#define LTP_FIELD_DIFFERENCE(name)                                        \
  if (field_bits(designed, index) != field_bits(board, index)) {          \
    using Type = decltype(joint::JointParameters::name);                  \
    out.push_back({#name, field_value<Type>(field_bits(designed, index)), \
                   field_value<Type>(field_bits(board, index))});         \
  }                                                                       \
  ++index;
  LTP_JOINT_PARAMETER_FIELDS(LTP_FIELD_DIFFERENCE)
#undef LTP_FIELD_DIFFERENCE
  return out;
}

ParameterDownload::ParameterDownload(uint8_t joint, const joint::JointParameters& block,
                                     protocol::Profile profile, Start start)
    : joint_(joint), profile_(profile), block_(joint::kParameterBlockBytes) {
  const std::size_t n = joint::serialize(block, block_.data(), block_.size());
  if (n != joint::kParameterBlockBytes) {
    fail("the block does not serialize");
    return;
  }
  if (joint::validate(block) != joint::ParameterError::kOk) {
    fail(std::string("the host's own block is invalid at field '") +
         joint::parameter_error_name(joint::validate(block)) + "'");
    return;
  }
  crc_ = crc::crc32(block_.data(), block_.size());
  chunks_ = protocol::parameter_chunk_count(static_cast<uint16_t>(block_.size()));
  if (start == Start::check_first) {
    state_ = State::checking;
    protocol::ParameterRequest check;
    check.joint = joint_;
    check.op = protocol::ParameterOp::read_begin;
    send(check);
  } else {
    state_ = State::writing;
    send(write_begin());
  }
}

protocol::ParameterRequest ParameterDownload::write_begin() const {
  protocol::ParameterRequest begin;
  begin.joint = joint_;
  begin.op = protocol::ParameterOp::write_begin;
  begin.block_length = static_cast<uint16_t>(block_.size());
  begin.block_crc = crc_;
  return begin;
}

void ParameterDownload::send(protocol::ParameterRequest request) {
  pending_ = request;
  due_ = true;
  awaiting_ = false;
  retries_ = 0;
}

void ParameterDownload::fail(const std::string& why) {
  state_ = State::failed;
  error_ = joint_name(joint_) + ": " + why;
  due_ = awaiting_ = false;
}

std::optional<protocol::CanFrame> ParameterDownload::next_request() {
  if (finished() || !due_) return std::nullopt;
  due_ = false;
  awaiting_ = true;
  return protocol::encode(profile_, pending_);
}

void ParameterDownload::on_timeout() {
  if (finished() || !awaiting_) return;
  if (++retries_ > kMaxRetries) {
    fail(std::string("no answer to ") + std::to_string(static_cast<int>(pending_.op)) + " after " +
         std::to_string(kMaxRetries + 1) + " tries (is the joint on the bus?)");
    return;
  }
  const int kept = retries_;
  // A repeated chunk is harmless on the joint side only for reads; a write restarts from begin
  // (the server answers an out-of-order chunk with bad_sequence).
  if (pending_.op == protocol::ParameterOp::write_chunk ||
      pending_.op == protocol::ParameterOp::write_commit) {
    send(write_begin());
  } else {
    send(pending_);
  }
  retries_ = kept;
}

void ParameterDownload::on_response(const protocol::ParameterResponse& r) {
  if (finished() || !awaiting_ || r.joint != joint_ || r.op != pending_.op) return;
  if ((r.op == protocol::ParameterOp::write_chunk || r.op == protocol::ParameterOp::read_chunk) &&
      r.chunk_index != pending_.chunk_index) {
    return;  // a stale answer to an earlier chunk
  }
  awaiting_ = false;
  if (r.status != protocol::ParameterStatus::ok) {
    if (r.status == protocol::ParameterStatus::rejected_by_module) {
      const auto e = static_cast<joint::ParameterError>(r.module_error);
      fail(std::string("the board refuses the block: ") + joint::parameter_error_name(e));
    } else if (r.status == protocol::ParameterStatus::not_allowed) {
      fail(
          "the board refuses a new block while it is active (parameters load only in off or safe "
          "stop)");
    } else {
      fail(std::string("the transfer failed: ") + protocol::to_string(r.status));
    }
    return;
  }
  protocol::ParameterRequest next;
  next.joint = joint_;
  switch (r.op) {
    case protocol::ParameterOp::write_begin:
      wrote_ = true;
      [[fallthrough]];
    case protocol::ParameterOp::write_chunk: {
      const uint8_t index = r.op == protocol::ParameterOp::write_begin
                                ? 0
                                : static_cast<uint8_t>(pending_.chunk_index + 1);
      if (index < chunks_) {
        next.op = protocol::ParameterOp::write_chunk;
        next.chunk_index = index;
        const std::size_t at = std::size_t{index} * protocol::kParameterChunkBytes;
        for (std::size_t b = 0; b < protocol::kParameterChunkBytes; ++b) {
          next.data[b] = at + b < block_.size() ? block_[at + b] : 0;
        }
      } else {
        next.op = protocol::ParameterOp::write_commit;
      }
      send(next);
      return;
    }
    case protocol::ParameterOp::write_commit:
      state_ = State::verifying;
      next.op = protocol::ParameterOp::read_begin;
      send(next);
      return;
    case protocol::ParameterOp::read_begin:
      if (r.block_length == block_.size() && r.block_crc == crc_) {
        state_ = State::verified;
        return;
      }
      if (state_ == State::checking) {  // it runs something else: write ours
        state_ = State::writing;
        send(write_begin());
        return;
      }
      // It runs something else: read it back to say what.
      state_ = State::reading_back;
      read_back_length_ = r.block_length;
      if (read_back_length_ == 0 || read_back_length_ > protocol::kMaxParameterBlockBytes) {
        fail("the board reports a block of " + std::to_string(read_back_length_) + " bytes");
        return;
      }
      read_back_.assign(read_back_length_, 0);
      next.op = protocol::ParameterOp::read_chunk;
      next.chunk_index = 0;
      send(next);
      return;
    case protocol::ParameterOp::read_chunk: {
      const std::size_t at = std::size_t{r.chunk_index} * protocol::kParameterChunkBytes;
      for (std::size_t b = 0; b < protocol::kParameterChunkBytes && at + b < read_back_.size();
           ++b) {
        read_back_[at + b] = r.data[b];
      }
      const auto count = protocol::parameter_chunk_count(read_back_length_);
      if (r.chunk_index + 1 < count) {
        next.op = protocol::ParameterOp::read_chunk;
        next.chunk_index = static_cast<uint8_t>(r.chunk_index + 1);
        send(next);
      } else {
        finish_read_back();
      }
      return;
    }
    case protocol::ParameterOp::abort:
      return;
  }
}

void ParameterDownload::finish_read_back() {
  const std::string field =
      read_back_.size() == block_.size()
          ? first_differing_field(read_back_.data(), block_.data(), block_.size())
          : std::string("the block's length (") + std::to_string(read_back_.size()) +
                " bytes, sent " + std::to_string(block_.size()) + ")";
  fail("the board runs a different block than the one written (CRC " + std::to_string(crc_) +
       " sent); first differing field: " +
       (field.empty() ? std::string("none (only the CRC differs)") : field));
}

}  // namespace ltp::coordinator
