// ltp-dbc: writes the protocol's DBC file from the codec's own signal tables
// (firmware/protocol messages.hpp, parameters.hpp), so the DBC and the code cannot drift.
//
//   ltp-dbc [--profile fd|classic] [--joints N | --robot CONFIG] [--output FILE]
//
// The torque, momentum and inertia signals are scaled per joint (WireScales): without --robot
// every joint has the protocol's default scales (the default parameter block's); with
// --robot, each joint the scales its designed block states (host::designed_wire_scales),
// so the DBC decodes that robot's bus.
// One DBC describes one bus configuration: the FD reference parts' lengths depend on the joint
// count, and on classic buses the reference records run across 8-byte chunks, so a signal
// that straddles two chunks cannot be described in DBC terms (it is listed in the chunk's
// comment instead). Every other message is the same in both profiles apart from its frame
// format (VFrameFormat StandardCAN_FD for FD frames with bit-rate switching).
//
// The "no value" code of a signal is given in its value table (VAL_) and its comment.
// Exit status: 0 written, 1 the file could not be written, 2 bad usage.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "ltp/host/board_parameters.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/program_options.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"

namespace {

using namespace ltp::protocol;

struct Signal {
  std::string name;
  SignalSpec spec;
  int mux = -1;  // -2: the multiplexor, >= 0: present when the multiplexor has this value
  std::vector<std::pair<int64_t, std::string>> values;
  std::string comment;
};

struct Message {
  uint32_t id;
  std::string name;
  uint8_t length;
  std::string sender;
  std::string receivers;
  std::vector<Signal> signals;
  std::string comment;
};

std::string number(double v) {
  // Every factor is a power of two and every bound an integer times one: %.17g is exact.
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double factor(const SignalSpec& s) {
  return std::ldexp(1.0, s.lsb_exponent);
}

Signal plain(const SignalSpec& s, std::string name = {}) {
  Signal sig{name.empty() ? s.name : std::move(name), s, -1, {}, {}};
  if (s.has_no_value) {
    sig.values.emplace_back(raw_no_value(s), "no_value");
    sig.comment = "raw " + std::to_string(raw_no_value(s)) + " means no value";
  }
  return sig;
}

std::vector<std::pair<int64_t, std::string>> mode_values() {
  return {{0, "off"},           {1, "passive_lead_through"}, {2, "active_lead_through"},
          {3, "position_hold"}, {4, "trajectory_replay"},    {5, "safe_stop"}};
}

std::string joint_node(int joint) {
  return "J" + std::to_string(joint);
}

std::string all_joints(int joints) {
  std::string out;
  for (int j = 1; j <= joints; ++j) out += (j > 1 ? "," : "") + joint_node(j);
  return out;
}

// A reference record's signals as DBC signals at a joint's scales: the inertia minifloat as
// its two linear parts (a DBC signal is raw x factor + offset; a minifloat is not).
std::vector<SignalSpec> dbc_reference_signals(const WireScales& w) {
  std::vector<SignalSpec> out;
  for (const SignalSpec& s : kReferenceSignals) {
    if (std::string_view(s.name) == kRefInertia.name) {
      out.push_back(kRefInertiaMantissa);
      out.push_back(kRefInertiaOctave);
    } else {
      out.push_back(scaled_signal(s, w));
    }
  }
  return out;
}

Signal described(const SignalSpec& s, std::string name, const WireScales& w) {
  Signal sig = plain(s, std::move(name));
  if (std::string_view(s.name) == kRefInertiaMantissa.name ||
      std::string_view(s.name) == kRefInertiaOctave.name) {
    sig.comment = "inertia M_ii [kg.m2] = (1 + inertia_mantissa / 512) * 2^(" +
                  std::to_string(w.inertia_min_exponent) +
                  " + inertia_octave); mantissa 511 with octave 7 means no value";
  }
  return sig;
}

std::vector<Message> messages(Profile profile, int joints, const std::vector<WireScales>& scales) {
  std::vector<Message> out;
  const std::string every = all_joints(joints);
  const std::string host_and_joints = "HOST," + every;

  Message stop{kIdEmergencyStop,
               "EmergencyStop",
               kEmergencyStopBytes,
               "HOST",
               host_and_joints,
               {},
               "Highest priority. Sent by the host (source 0) or a joint (1..14)."};
  stop.signals.push_back(plain(kStopSource));
  Signal reason = plain(kStopReasonSignal);
  reason.values = {{0, "operator_button"}, {1, "host_fault"}, {2, "joint_fault"}, {3, "bus_fault"}};
  stop.signals.push_back(reason);
  out.push_back(stop);

  for (int j = 1; j <= joints; ++j) {
    Message m{kIdFaultReportBase + static_cast<uint32_t>(j),
              "FaultReport_" + joint_node(j),
              kFaultReportBytes,
              joint_node(j),
              "HOST",
              {},
              "Sent when a fault flag latches; flags as in docs/firmware.md."};
    for (const SignalSpec& s : kFaultReportSignals) {
      Signal sig = plain(s);
      if (&s == &kFaultReportSignals[1]) sig.values = mode_values();
      m.signals.push_back(sig);
    }
    out.push_back(m);
  }

  Message mode{kIdModeCommand,
               "ModeCommand",
               kModeCommandBytes,
               "HOST",
               every,
               {},
               "joint 0 addresses every joint."};
  mode.signals.push_back(plain(kModeJoint));
  Signal kind = plain(kModeKind);
  kind.values = {{0, "set_mode"}, {1, "rearm"}};
  mode.signals.push_back(kind);
  Signal mode_sig = plain(kModeMode);
  mode_sig.values = mode_values();
  mode.signals.push_back(mode_sig);
  out.push_back(mode);

  Message sync{kIdSync,
               "Sync",
               kSyncBytes,
               "HOST",
               every,
               {},
               "Opens a host cycle, each joint answers with its state. Required on classic buses; "
               "optional on FD buses, where the reference parts carry the sequence."};
  sync.signals.push_back(plain(kSyncSequence));
  out.push_back(sync);

  JointReference none[kMaxJoints] = {};
  CanFrame frames[kClassicReferenceChunks];
  const uint8_t count = encode_references(profile, 0, none, static_cast<uint8_t>(joints), frames);
  if (profile == Profile::fd) {
    for (uint8_t part = 0; part < count; ++part) {
      Message m{
          frames[part].id,
          "References_P" + std::to_string(part),
          frames[part].length,
          "HOST",
          every,
          {},
          "Reference records of joints " + std::to_string(part * kReferencesPerFdPart + 1) + ".."};
      m.signals.push_back(plain(kFdReferenceSequence));
      m.signals.push_back(plain(kFdReferenceCount));
      int last = 0;
      for (int r = 0; r < kReferencesPerFdPart; ++r) {
        const int joint = part * kReferencesPerFdPart + r + 1;
        if (joint > joints) break;
        last = joint;
        for (const SignalSpec& s :
             dbc_reference_signals(scales[static_cast<std::size_t>(joint - 1)])) {
          SignalSpec placed = s;
          placed.start_bit = static_cast<uint16_t>(8 * kFdReferenceHeaderBytes +
                                                   r * 8 * kReferenceRecordBytes + s.start_bit);
          m.signals.push_back(described(placed, joint_node(joint) + "_" + s.name,
                                        scales[static_cast<std::size_t>(joint - 1)]));
        }
      }
      m.comment += std::to_string(last);
      out.push_back(m);
    }
  } else {
    for (uint8_t chunk = 0; chunk < count; ++chunk) {
      Message m{frames[chunk].id,
                "ReferenceChunk_" + std::to_string(chunk),
                frames[chunk].length,
                "HOST",
                every,
                {},
                "Bytes " + std::to_string(8 * chunk) + ".." +
                    std::to_string(8 * chunk + frames[chunk].length - 1) +
                    " of the concatenated reference records (11 bytes a joint)."};
      std::string split;
      for (int joint = 1; joint <= joints; ++joint) {
        for (const SignalSpec& s :
             dbc_reference_signals(scales[static_cast<std::size_t>(joint - 1)])) {
          const uint32_t first =
              static_cast<uint32_t>(joint - 1) * 8 * kReferenceRecordBytes + s.start_bit;
          const uint32_t last = first + s.bit_count - 1;
          const uint32_t lo = 64u * chunk;
          const uint32_t hi = lo + 8u * frames[chunk].length;  // exclusive
          const std::string name = joint_node(joint) + "_" + s.name;
          if (first >= lo && last < hi) {
            SignalSpec placed = s;
            placed.start_bit = static_cast<uint16_t>(first - lo);
            m.signals.push_back(
                described(placed, name, scales[static_cast<std::size_t>(joint - 1)]));
          } else if ((first >= lo && first < hi) || (last >= lo && last < hi)) {
            split += " " + name;
          }
        }
      }
      if (!split.empty()) m.comment += " Split across chunks, not described here:" + split + ".";
      out.push_back(m);
    }
  }

  for (int j = 1; j <= joints; ++j) {
    Message m{kIdStateBase + static_cast<uint32_t>(j),
              "State_" + joint_node(j),
              kStateBytes,
              joint_node(j),
              "HOST",
              {},
              "Once per host cycle (after the Sync, or on FD the first reference part of a new "
              "sequence)."};
    for (const SignalSpec& s : kStateSignals) {
      Signal sig = plain(scaled_signal(s, scales[static_cast<std::size_t>(j - 1)]));
      if (&s == &kStateSignals[4]) sig.values = mode_values();
      m.signals.push_back(sig);
    }
    out.push_back(m);
  }

  const auto parameter_message = [&](bool request, int j) {
    Message m{
        (request ? kIdParameterRequestBase : kIdParameterResponseBase) + static_cast<uint32_t>(j),
        std::string(request ? "ParameterRequest_" : "ParameterResponse_") + joint_node(j),
        kParameterFrameBytes,
        request ? "HOST" : joint_node(j),
        request ? joint_node(j) : "HOST",
        {},
        "Chunked parameter block transfer; op multiplexes the rest."};
    Signal op = plain(kParameterOp);
    op.mux = -2;
    op.values = {{1, "write_begin"}, {2, "write_chunk"}, {3, "write_commit"},
                 {4, "read_begin"},  {5, "read_chunk"},  {6, "abort"}};
    m.signals.push_back(op);
    const auto muxed = [](const SignalSpec& s, int value, std::string name) {
      Signal sig = plain(s, std::move(name));
      sig.mux = value;
      return sig;
    };
    if (request) {
      m.signals.push_back(muxed(kParameterLength, 1, "block_length"));
      m.signals.push_back(muxed(kParameterCrc, 1, "block_crc"));
      m.signals.push_back(muxed(kParameterChunkIndex, 2, "write_chunk_index"));
      for (const SignalSpec& d : kParameterData)
        m.signals.push_back(muxed(d, 2, std::string("write_") + d.name));
      m.signals.push_back(muxed(kParameterChunkIndex, 5, "read_chunk_index"));
    } else {
      Signal status = plain(kParameterStatusSignal);
      status.values = {{0, "ok"},           {1, "bad_length"},         {2, "bad_crc"},
                       {3, "bad_sequence"}, {4, "rejected_by_module"}, {5, "not_allowed"},
                       {6, "bad_request"}};
      m.signals.push_back(status);
      m.signals.push_back(muxed(kParameterChunkIndex, 2, "write_chunk_index"));
      m.signals.push_back(muxed(kParameterModuleError, 3, "module_error"));
      m.signals.push_back(muxed(kParameterLength, 4, "block_length"));
      m.signals.push_back(muxed(kParameterCrc, 4, "block_crc"));
      m.signals.push_back(muxed(kParameterChunkIndex, 5, "read_chunk_index"));
      for (const SignalSpec& d : kParameterData)
        m.signals.push_back(muxed(d, 5, std::string("read_") + d.name));
    }
    return m;
  };
  for (int j = 1; j <= joints; ++j) out.push_back(parameter_message(true, j));
  for (int j = 1; j <= joints; ++j) out.push_back(parameter_message(false, j));
  return out;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' ? '\'' : c;
  return out + "\"";
}

void write_dbc(std::ostream& os, Profile profile, int joints,
               const std::vector<WireScales>& scales) {
  const std::vector<Message> all = messages(profile, joints, scales);
  os << "VERSION \"ltp protocol, generated by ltp-dbc from firmware/protocol; profile "
     << (profile == Profile::fd ? "fd" : "classic") << ", " << joints << " joints\"\n\n";
  os << "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\n";
  os << "BS_:\n\n";
  os << "BU_: HOST";
  for (int j = 1; j <= joints; ++j) os << " " << joint_node(j);
  os << "\n\n";
  for (const Message& m : all) {
    os << "BO_ " << m.id << " " << m.name << ": " << int{m.length} << " " << m.sender << "\n";
    for (const Signal& s : m.signals) {
      os << " SG_ " << s.name;
      if (s.mux == -2) os << " M";
      if (s.mux >= 0) os << " m" << s.mux;
      const double f = factor(s.spec);
      os << " : " << s.spec.start_bit << "|" << int{s.spec.bit_count} << "@1"
         << (s.spec.is_signed ? "-" : "+") << " (" << number(f) << ",0) ["
         << number(static_cast<double>(raw_min(s.spec)) * f) << "|"
         << number(static_cast<double>(raw_max(s.spec)) * f) << "] " << quoted(s.spec.unit) << " "
         << m.receivers << "\n";
    }
    os << "\n";
  }
  for (const Message& m : all) {
    if (!m.comment.empty()) os << "CM_ BO_ " << m.id << " " << quoted(m.comment) << ";\n";
    for (const Signal& s : m.signals) {
      if (!s.comment.empty())
        os << "CM_ SG_ " << m.id << " " << s.name << " " << quoted(s.comment) << ";\n";
    }
  }
  os << "BA_DEF_ BO_ \"VFrameFormat\" ENUM "
        "\"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
        "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
        "\"reserved\",\"reserved\","
        "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n";
  os << "BA_DEF_ \"BusType\" STRING ;\n";
  os << "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n";
  os << "BA_DEF_DEF_ \"BusType\" \"CAN\";\n";
  os << "BA_ \"BusType\" \"" << (profile == Profile::fd ? "CAN FD" : "CAN") << "\";\n";
  if (profile == Profile::fd) {
    for (const Message& m : all) os << "BA_ \"VFrameFormat\" BO_ " << m.id << " 14;\n";
  }
  for (const Message& m : all) {
    for (const Signal& s : m.signals) {
      if (s.values.empty()) continue;
      os << "VAL_ " << m.id << " " << s.name;
      for (const auto& [raw, label] : s.values) os << " " << raw << " " << quoted(label);
      os << " ;\n";
    }
  }
}

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: ltp-dbc [--profile fd|classic] [--joints 1..14 | --robot CONFIG] [--output "
               "FILE]\n       ltp-dbc --help | --version\n");
}

int usage(const std::string& message) {
  std::cerr << "ltp-dbc: " << message << "\n";
  std::cerr.flush();
  print_usage(stderr);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Profile profile = Profile::fd;
  int joints = 7;
  std::string output;
  std::string robot;
  for (int i = 1; i < argc; ++i) {
    const std::string_view option = argv[i];
    if (const auto status = ltp::cli::standard_option(option, "ltp-dbc", print_usage))
      return *status;
    if (option != "--profile" && option != "--joints" && option != "--output" &&
        option != "--robot") {
      return usage("unknown option '" + std::string(option) + "'");
    }
    if (i + 1 >= argc) return usage("option '" + std::string(option) + "' needs a value");
    const std::string value = argv[++i];
    if (option == "--profile") {
      if (value == "fd") {
        profile = Profile::fd;
      } else if (value == "classic") {
        profile = Profile::classic;
      } else {
        return usage("profile must be fd or classic, not '" + value + "'");
      }
    } else if (option == "--joints") {
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || n < 1 || n > kMaxJoints)
        return usage("joints must be 1..14, not '" + value + "'");
      joints = static_cast<int>(n);
    } else if (option == "--output") {
      output = value;
    } else if (option == "--robot") {
      robot = value;
    } else {
      return usage("unknown option '" + std::string(option) + "'");
    }
  }
  std::vector<WireScales> scales(kMaxJoints);
  if (!robot.empty()) {
    try {
      const ltp::host::LoadedRobot loaded = ltp::host::load_robot(robot);
      joints = loaded.model.actuated_joints();
      if (joints < 1 || joints > kMaxJoints)
        return usage(robot + ": " + std::to_string(joints) +
                     " actuated joints, the bus carries 1..14");
      const std::vector<WireScales> designed = ltp::host::designed_wire_scales(loaded.model);
      // The DBC's joints are the CAN nodes: joint i of the robot is node can_node_id.
      for (int j = 0; j < joints; ++j) {
        const int node = loaded.model.actuated(j).actuator.can_node_id;
        if (node < 1 || node > kMaxJoints)
          return usage(robot + ": joint " + std::to_string(j + 1) + " has can_node_id " +
                       std::to_string(node));
        scales[static_cast<std::size_t>(node - 1)] = designed[static_cast<std::size_t>(j)];
      }
    } catch (const std::exception& e) {
      std::cerr << "ltp-dbc: " << e.what() << "\n";
      return 1;
    }
  }
  std::ostringstream text;
  write_dbc(text, profile, joints, scales);
  if (output.empty()) {
    std::cout << text.str();
    return std::cout ? 0 : 1;
  }
  std::ofstream file(output, std::ios::binary);
  file << text.str();
  file.close();
  if (!file) {
    std::cerr << "ltp-dbc: cannot write " << output << "\n";
    return 1;
  }
  return 0;
}
