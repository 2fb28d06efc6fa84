#include "ltp/protocol/parameters.hpp"

namespace ltp::protocol {
namespace {

bool joint_in_range(uint32_t joint) { return joint >= 1 && joint <= kMaxJoints; }

void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v & 0xFFu);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>((v >> (8 * i)) & 0xFFu);
}
uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

bool op_in_range(uint8_t op) {
  return op >= static_cast<uint8_t>(ParameterOp::write_begin) && op <= static_cast<uint8_t>(ParameterOp::abort);
}

}  // namespace

const char* to_string(ParameterStatus status) {
  switch (status) {
    case ParameterStatus::ok: return "ok";
    case ParameterStatus::bad_length: return "bad length";
    case ParameterStatus::bad_crc: return "bad CRC";
    case ParameterStatus::bad_sequence: return "bad sequence";
    case ParameterStatus::rejected_by_module: return "rejected by the joint module";
    case ParameterStatus::not_allowed: return "not allowed in the joint's mode";
    case ParameterStatus::bad_request: return "bad request";
  }
  return "?";
}

CanFrame encode(Profile profile, const ParameterRequest& m) {
  CanFrame f = make_frame(profile, kIdParameterRequestBase + m.joint, kParameterFrameBytes);
  f.data[0] = static_cast<uint8_t>(m.op);
  if (m.op == ParameterOp::write_begin) {
    put_u16(&f.data[2], m.block_length);
    put_u32(&f.data[4], m.block_crc);
  } else {
    f.data[2] = m.chunk_index;
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i) f.data[3 + i] = m.data[i];
  }
  return f;
}

DecodeStatus decode(const CanFrame& f, ParameterRequest& out) {
  if (f.extended || f.id < kIdParameterRequestBase || !joint_in_range(f.id - kIdParameterRequestBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kParameterFrameBytes) return DecodeStatus::wrong_length;
  if (!op_in_range(f.data[0]) || f.data[1] != 0) return DecodeStatus::out_of_range;
  ParameterRequest r;
  r.joint = static_cast<uint8_t>(f.id - kIdParameterRequestBase);
  r.op = static_cast<ParameterOp>(f.data[0]);
  if (r.op == ParameterOp::write_begin) {
    r.block_length = get_u16(&f.data[2]);
    r.block_crc = get_u32(&f.data[4]);
  } else {
    r.chunk_index = f.data[2];
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i) r.data[i] = f.data[3 + i];
  }
  out = r;
  return DecodeStatus::ok;
}

CanFrame encode(Profile profile, const ParameterResponse& m) {
  CanFrame f = make_frame(profile, kIdParameterResponseBase + m.joint, kParameterFrameBytes);
  f.data[0] = static_cast<uint8_t>(m.op);
  f.data[1] = static_cast<uint8_t>(m.status);
  if (m.op == ParameterOp::read_begin) {
    put_u16(&f.data[2], m.block_length);
    put_u32(&f.data[4], m.block_crc);
  } else if (m.op == ParameterOp::write_commit) {
    put_u16(&f.data[2], static_cast<uint16_t>(m.module_error));
  } else {
    f.data[2] = m.chunk_index;
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i) f.data[3 + i] = m.data[i];
  }
  return f;
}

DecodeStatus decode(const CanFrame& f, ParameterResponse& out) {
  if (f.extended || f.id < kIdParameterResponseBase || !joint_in_range(f.id - kIdParameterResponseBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kParameterFrameBytes) return DecodeStatus::wrong_length;
  if (!op_in_range(f.data[0]) || f.data[1] >= kParameterStatusCount) return DecodeStatus::out_of_range;
  ParameterResponse r;
  r.joint = static_cast<uint8_t>(f.id - kIdParameterResponseBase);
  r.op = static_cast<ParameterOp>(f.data[0]);
  r.status = static_cast<ParameterStatus>(f.data[1]);
  if (r.op == ParameterOp::read_begin) {
    r.block_length = get_u16(&f.data[2]);
    r.block_crc = get_u32(&f.data[4]);
  } else if (r.op == ParameterOp::write_commit) {
    r.module_error = static_cast<int16_t>(get_u16(&f.data[2]));
  } else {
    r.chunk_index = f.data[2];
    for (uint8_t i = 0; i < kParameterChunkBytes; ++i) r.data[i] = f.data[3 + i];
  }
  out = r;
  return DecodeStatus::ok;
}

ParameterResponse ParameterServer::reply(const ParameterRequest& request, ParameterStatus status) const {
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
      const uint8_t n = left < kParameterChunkBytes ? static_cast<uint8_t>(left) : kParameterChunkBytes;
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
      if (access_.validate_and_apply == nullptr) return reply(request, ParameterStatus::not_allowed);
      const int16_t error = access_.validate_and_apply(access_.context, block_, length_);
      ParameterResponse r = reply(request, error == 0 ? ParameterStatus::ok : ParameterStatus::rejected_by_module);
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
      for (uint8_t i = 0; i < kParameterChunkBytes && offset + i < length_; ++i) r.data[i] = block_[offset + i];
      return r;
    }
    case ParameterOp::abort:
      state_ = State::idle;
      return reply(request, ParameterStatus::ok);
  }
  return reply(request, ParameterStatus::bad_request);
}

}  // namespace ltp::protocol
