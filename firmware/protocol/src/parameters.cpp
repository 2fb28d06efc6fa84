#include "ltp/protocol/parameters.hpp"

namespace ltp::protocol {
namespace {

bool joint_in_range(uint32_t joint) {
  return joint >= 1 && joint <= kMaxJoints;
}

bool op_in_range(uint32_t op) {
  return op >= static_cast<uint8_t>(ParameterOp::write_begin) &&
         op <= static_cast<uint8_t>(ParameterOp::abort);
}

}  // namespace

const char* to_string(ParameterStatus status) {
  switch (status) {
    case ParameterStatus::ok:
      return "ok";
    case ParameterStatus::bad_length:
      return "bad length";
    case ParameterStatus::bad_crc:
      return "bad CRC";
    case ParameterStatus::bad_sequence:
      return "bad sequence";
    case ParameterStatus::rejected_by_module:
      return "rejected by the joint module";
    case ParameterStatus::not_allowed:
      return "not allowed in the joint's mode";
    case ParameterStatus::bad_request:
      return "bad request";
  }
  return "?";
}

CanFrame encode(Profile profile, const ParameterRequest& m) {
  CanFrame f = make_frame(profile, kIdParameterRequestBase + m.joint, kParameterFrameBytes);
  encode_uint(f.data, kParameterOp, static_cast<uint32_t>(m.op));
  if (m.op == ParameterOp::write_begin) {
    encode_uint(f.data, kParameterLength, m.block_length);
    encode_uint(f.data, kParameterCrc, m.block_crc);
  } else {
    encode_uint(f.data, kParameterChunkIndex, m.chunk_index);
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i)
      encode_uint(f.data, kParameterData[i], m.data[i]);
  }
  return f;
}

DecodeStatus decode(const CanFrame& f, ParameterRequest& out) {
  if (f.extended || f.id < kIdParameterRequestBase ||
      !joint_in_range(f.id - kIdParameterRequestBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kParameterFrameBytes) return DecodeStatus::wrong_length;
  const uint32_t op = decode_uint(f.data, kParameterOp);
  if (!op_in_range(op) || decode_uint(f.data, kParameterStatusSignal) != 0)
    return DecodeStatus::out_of_range;
  ParameterRequest r;
  r.joint = static_cast<uint8_t>(f.id - kIdParameterRequestBase);
  r.op = static_cast<ParameterOp>(op);
  if (r.op == ParameterOp::write_begin) {
    r.block_length = static_cast<uint16_t>(decode_uint(f.data, kParameterLength));
    r.block_crc = decode_uint(f.data, kParameterCrc);
  } else {
    r.chunk_index = static_cast<uint8_t>(decode_uint(f.data, kParameterChunkIndex));
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i)
      r.data[i] = static_cast<uint8_t>(decode_uint(f.data, kParameterData[i]));
  }
  out = r;
  return DecodeStatus::ok;
}

CanFrame encode(Profile profile, const ParameterResponse& m) {
  CanFrame f = make_frame(profile, kIdParameterResponseBase + m.joint, kParameterFrameBytes);
  encode_uint(f.data, kParameterOp, static_cast<uint32_t>(m.op));
  encode_uint(f.data, kParameterStatusSignal, static_cast<uint32_t>(m.status));
  if (m.op == ParameterOp::read_begin) {
    encode_uint(f.data, kParameterLength, m.block_length);
    encode_uint(f.data, kParameterCrc, m.block_crc);
  } else if (m.op == ParameterOp::write_commit) {
    // Two's complement in 16 bits: the raw field holds the int16 bit pattern.
    put_bits(f.data, kParameterModuleError.start_bit, kParameterModuleError.bit_count,
             static_cast<uint16_t>(m.module_error));
  } else {
    encode_uint(f.data, kParameterChunkIndex, m.chunk_index);
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i)
      encode_uint(f.data, kParameterData[i], m.data[i]);
  }
  return f;
}

DecodeStatus decode(const CanFrame& f, ParameterResponse& out) {
  if (f.extended || f.id < kIdParameterResponseBase ||
      !joint_in_range(f.id - kIdParameterResponseBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kParameterFrameBytes) return DecodeStatus::wrong_length;
  const uint32_t op = decode_uint(f.data, kParameterOp);
  const uint32_t status = decode_uint(f.data, kParameterStatusSignal);
  if (!op_in_range(op) || status >= kParameterStatusCount) return DecodeStatus::out_of_range;
  ParameterResponse r;
  r.joint = static_cast<uint8_t>(f.id - kIdParameterResponseBase);
  r.op = static_cast<ParameterOp>(op);
  r.status = static_cast<ParameterStatus>(status);
  if (r.op == ParameterOp::read_begin) {
    r.block_length = static_cast<uint16_t>(decode_uint(f.data, kParameterLength));
    r.block_crc = decode_uint(f.data, kParameterCrc);
  } else if (r.op == ParameterOp::write_commit) {
    r.module_error = static_cast<int16_t>(decode_uint(f.data, kParameterModuleError));
  } else {
    r.chunk_index = static_cast<uint8_t>(decode_uint(f.data, kParameterChunkIndex));
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i)
      r.data[i] = static_cast<uint8_t>(decode_uint(f.data, kParameterData[i]));
  }
  out = r;
  return DecodeStatus::ok;
}

ParameterResponse ParameterServer::reply(const ParameterRequest& request,
                                         ParameterStatus status) const {
  ParameterResponse r;
  r.joint = request.joint;
  r.op = request.op;
  r.status = status;
  r.chunk_index = request.chunk_index;
  return r;
}

ParameterResponse ParameterServer::handle(const ParameterRequest& request) {
  switch (request.op) {
    case ParameterOp::write_begin: {
      if (access_.write_allowed != nullptr && !access_.write_allowed(access_.context)) {
        return reply(request, ParameterStatus::not_allowed);
      }
      if (request.block_length == 0 || request.block_length > kMaxParameterBlockBytes) {
        return reply(request, ParameterStatus::bad_length);
      }
      state_ = State::writing;
      length_ = request.block_length;
      crc_ = request.block_crc;
      received_ = 0;
      next_chunk_ = 0;
      return reply(request, ParameterStatus::ok);
    }
    case ParameterOp::write_chunk: {
      if (state_ != State::writing || request.chunk_index != next_chunk_) {
        // A lost or repeated chunk spoils the transfer: the host starts again.
        state_ = State::idle;
        return reply(request, ParameterStatus::bad_sequence);
      }
      const uint16_t left = static_cast<uint16_t>(length_ - received_);
      if (left == 0) {
        state_ = State::idle;
        return reply(request, ParameterStatus::bad_length);
      }
      const uint8_t n =
          left < kParameterChunkBytes ? static_cast<uint8_t>(left) : kParameterChunkBytes;
      for (uint8_t i = 0; i < n; ++i) block_[received_ + i] = request.data[i];
      received_ = static_cast<uint16_t>(received_ + n);
      ++next_chunk_;
      return reply(request, ParameterStatus::ok);
    }
    case ParameterOp::write_commit: {
      if (state_ != State::writing) return reply(request, ParameterStatus::bad_sequence);
      state_ = State::idle;
      if (received_ != length_) return reply(request, ParameterStatus::bad_length);
      if (crc::crc32(block_, length_) != crc_) return reply(request, ParameterStatus::bad_crc);
      if (access_.validate_and_apply == nullptr)
        return reply(request, ParameterStatus::not_allowed);
      const int16_t error = access_.validate_and_apply(access_.context, block_, length_);
      ParameterResponse r =
          reply(request, error == 0 ? ParameterStatus::ok : ParameterStatus::rejected_by_module);
      r.module_error = error;
      return r;
    }
    case ParameterOp::read_begin: {
      if (access_.serialize == nullptr) return reply(request, ParameterStatus::not_allowed);
      const uint16_t n = access_.serialize(access_.context, block_, kMaxParameterBlockBytes);
      if (n == 0 || n > kMaxParameterBlockBytes) {
        state_ = State::idle;
        return reply(request, ParameterStatus::bad_length);
      }
      state_ = State::read_ready;
      length_ = n;
      crc_ = crc::crc32(block_, n);
      ParameterResponse r = reply(request, ParameterStatus::ok);
      r.block_length = length_;
      r.block_crc = crc_;
      return r;
    }
    case ParameterOp::read_chunk: {
      if (state_ != State::read_ready || request.chunk_index >= parameter_chunk_count(length_)) {
        return reply(request, ParameterStatus::bad_sequence);
      }
      ParameterResponse r = reply(request, ParameterStatus::ok);
      const uint16_t offset = static_cast<uint16_t>(request.chunk_index * kParameterChunkBytes);
      for (uint8_t i = 0; i < kParameterChunkBytes && offset + i < length_; ++i)
        r.data[i] = block_[offset + i];
      return r;
    }
    case ParameterOp::abort:
      state_ = State::idle;
      return reply(request, ParameterStatus::ok);
  }
  return reply(request, ParameterStatus::bad_request);
}

}  // namespace ltp::protocol
