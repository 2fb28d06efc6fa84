// Writes frames produced by the codec, one JSON object a line, with the values the encoder was
// given (in physical units, all on the signals' grids so that they travel exactly), for
// check_dbc.py to decode through the generated DBC and compare. Signal names follow the DBC
// (tools/protocol/ltp_dbc.cpp); the values come from the message structs, not from the tables.
//
//   protocol_dbc_samples --profile fd|classic --joints N
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"

namespace {

using namespace ltp::protocol;
using Values = std::map<std::string, std::string>;  // name -> JSON value (number or {"raw": n})

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
template <int F>
std::string q(ltp::fx::Q<F> v) {
  return v.raw() == kNoValueRaw ? std::string("null") : num(v.to_double());
}

void emit(const CanFrame& f, const Values& values) {
  std::printf("{\"id\": %u, \"fd\": %s, \"data\": \"", f.id, f.fd ? "true" : "false");
  for (uint8_t i = 0; i < f.length; ++i) std::printf("%02x", f.data[i]);
  std::printf("\", \"signals\": {");
  bool first = true;
  for (const auto& [name, value] : values) {
    std::printf("%s\"%s\": %s", first ? "" : ", ", name.c_str(), value.c_str());
    first = false;
  }
  std::printf("}}\n");
}

JointReference reference(int joint, int variant) {
  JointReference r;
  r.q_ref_rad = ltp::fx::Q16::from_raw((variant == 1 ? -1 : 1) * (100003 + 4099 * joint));
  r.qd_ref_rad_s = ltp::fx::Q16::from_raw((-2000 + 301 * joint) << 6);
  // On the default WireScales' grids and inside their ranges (2^-10 Nm, +-8 Nm; 2^-18 N m s).
  r.gravity_torque_nm = ltp::fx::Q16::from_raw((1200 - 170 * joint) << 8);
  r.model_torque_nm =
      variant == 2 && joint == 2 ? kNoValue : ltp::fx::Q16::from_raw((-55 * joint) << 8);
  // An exact minifloat code: octave joint % 8, mantissa 23 joint.
  r.inertia_kgm2 =
      variant == 2 && joint == 1
          ? ltp::fx::Q<26>::from_raw(kNoValueRaw)
          : ltp::fx::Q<26>::from_raw((512 + 23 * joint)
                                     << (WireScales{}.inertia_min_exponent + 26 - 9 + joint % 8));
  r.coupled_momentum_nms = ltp::fx::Q24::from_raw((7 * joint - 50) << 6);
  return r;
}

void add_reference(Values& v, int joint, const JointReference& r) {
  const std::string p = "J" + std::to_string(joint) + "_";
  v[p + "q_ref"] = q(r.q_ref_rad);
  v[p + "qd_ref"] = q(r.qd_ref_rad_s);
  v[p + "gravity_torque"] = q(r.gravity_torque_nm);
  v[p + "model_torque"] = q(r.model_torque_nm);
  // The minifloat as its two DBC parts, from the values above (not from the codec).
  const bool none = r.inertia_kgm2.raw() == kNoValueRaw;
  v[p + "inertia_mantissa"] = std::to_string(none ? 511 : 23 * joint);
  v[p + "inertia_octave"] = std::to_string(none ? 7 : joint % 8);
  v[p + "coupled_momentum"] = q(r.coupled_momentum_nms);
}

}  // namespace

int main(int argc, char** argv) {
  Profile profile = Profile::fd;
  int joints = 7;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--profile") == 0)
      profile = std::strcmp(argv[i + 1], "classic") == 0 ? Profile::classic : Profile::fd;
    if (std::strcmp(argv[i], "--joints") == 0) joints = std::atoi(argv[i + 1]);
  }
  if (joints < 1 || joints > kMaxJoints) return 2;

  emit(encode(profile, EmergencyStop{3, StopReason::joint_fault}),
       {{"source_node", "3"}, {"reason", "2"}});
  emit(encode(profile, Sync{201}), {{"sequence", "201"}});
  emit(encode(profile, ModeCommand{0, ModeCommandKind::set_mode, JointMode::trajectory_replay}),
       {{"joint", "0"}, {"kind", "0"}, {"mode", "4"}});
  emit(encode(profile,
              ModeCommand{static_cast<uint8_t>(joints), ModeCommandKind::rearm, JointMode::off}),
       {{"joint", std::to_string(joints)}, {"kind", "1"}, {"mode", "0"}});

  for (int j = 1; j <= joints; ++j) {
    const FaultReport f{static_cast<uint8_t>(j), 0x80000011u + static_cast<uint32_t>(j),
                        JointMode::safe_stop, static_cast<uint8_t>(j + 1),
                        static_cast<uint16_t>(60000 + j)};
    emit(encode(profile, f), {{"fault_flags", std::to_string(f.fault_flags)},
                              {"mode", "5"},
                              {"detail_code", std::to_string(f.detail_code)},
                              {"joint_counter", std::to_string(f.joint_counter)}});
    JointState s;
    s.joint = static_cast<uint8_t>(j);
    s.q_rad = ltp::fx::Q16::from_raw(-300007 + 40009 * j);
    s.qd_rad_s = ltp::fx::Q16::from_raw((4000 - 613 * j) << 6);
    s.motor_torque_nm =
        j == 3 ? kNoValue : ltp::fx::Q16::from_raw((10 * j - 60) << 12);  // 2^-4 Nm, +-7.9 Nm
    s.tau_ext_nm = ltp::fx::Q16::from_raw((-900 + 111 * j) << 6);         // 2^-10 Nm
    s.mode = static_cast<JointMode>(j % kJointModeCount);
    s.fault = j % 3 == 0;
    s.sequence_echo = static_cast<uint8_t>(j % 4);
    s.joint_counter = static_cast<uint8_t>((j * 3) % 4);
    emit(encode(profile, s), {{"q", q(s.q_rad)},
                              {"qd", q(s.qd_rad_s)},
                              {"motor_torque", q(s.motor_torque_nm)},
                              {"tau_ext", q(s.tau_ext_nm)},
                              {"mode", std::to_string(j % kJointModeCount)},
                              {"fault", s.fault ? "1" : "0"},
                              {"sequence_echo", std::to_string(s.sequence_echo)},
                              {"joint_counter", std::to_string(s.joint_counter)}});

    ParameterRequest begin;
    begin.joint = static_cast<uint8_t>(j);
    begin.op = ParameterOp::write_begin;
    begin.block_length = 156;
    begin.block_crc = 0xCBF43926u;
    emit(encode(profile, begin),
         {{"op", "1"}, {"block_length", "156"}, {"block_crc", "3421780262"}});
    ParameterRequest chunk;
    chunk.joint = static_cast<uint8_t>(j);
    chunk.op = ParameterOp::write_chunk;
    chunk.chunk_index = 17;
    const uint8_t bytes[5] = {0x01, 0x80, 0xFF, 0x7E, static_cast<uint8_t>(j)};
    std::memcpy(chunk.data, bytes, 5);
    Values cv{{"op", "2"}, {"write_chunk_index", "17"}};
    for (int i = 0; i < 5; ++i) cv["write_data" + std::to_string(i)] = std::to_string(bytes[i]);
    emit(encode(profile, chunk), cv);

    ParameterResponse commit;
    commit.joint = static_cast<uint8_t>(j);
    commit.op = ParameterOp::write_commit;
    commit.status = ParameterStatus::rejected_by_module;
    commit.module_error = static_cast<int16_t>(-7 * j);
    emit(encode(profile, commit),
         {{"op", "3"}, {"status", "4"}, {"module_error", std::to_string(-7 * j)}});
    ParameterResponse read;
    read.joint = static_cast<uint8_t>(j);
    read.op = ParameterOp::read_chunk;
    read.chunk_index = 30;
    std::memcpy(read.data, bytes, 5);
    Values rv{{"op", "5"}, {"status", "0"}, {"read_chunk_index", "30"}};
    for (int i = 0; i < 5; ++i) rv["read_data" + std::to_string(i)] = std::to_string(bytes[i]);
    emit(encode(profile, read), rv);
    ParameterResponse rb;
    rb.joint = static_cast<uint8_t>(j);
    rb.op = ParameterOp::read_begin;
    rb.block_length = 156;
    rb.block_crc = 0x12345678u;
    emit(encode(profile, rb),
         {{"op", "4"}, {"status", "0"}, {"block_length", "156"}, {"block_crc", "305419896"}});
  }

  for (int variant = 0; variant < 3; ++variant) {
    JointReference refs[kMaxJoints];
    for (int j = 0; j < joints; ++j) refs[j] = reference(j + 1, variant);
    CanFrame frames[kClassicReferenceChunks];
    const uint8_t n = encode_references(profile, static_cast<uint8_t>(10 + variant), refs,
                                        static_cast<uint8_t>(joints), frames);
    for (uint8_t i = 0; i < n; ++i) {
      Values v;
      if (profile == Profile::fd) {
        v["sequence"] = std::to_string(10 + variant);
        const int first = i * kReferencesPerFdPart;
        const int count =
            joints - first < kReferencesPerFdPart ? joints - first : kReferencesPerFdPart;
        v["record_count"] = std::to_string(count);
        for (int r = 0; r < count; ++r) add_reference(v, first + r + 1, refs[first + r]);
      } else {
        // Every joint's values; the checker uses those the chunk's DBC message describes.
        for (int j = 0; j < joints; ++j) add_reference(v, j + 1, refs[j]);
      }
      emit(frames[i], v);
    }
  }
  return 0;
}
