// The receive paths: a JointLink of each profile for joints 1, 7 and 14, and a HostLink, fed the
// same frame stream. For any stream: no undefined behaviour; every non-ok result is counted
// once (errors().total() equals the number of rejected frames); a link reports an event only
// for an accepted frame; the reference it holds changes only with a reference event.
#include <cstring>

#include "fuzz_input.hpp"
#include "ltp/protocol/links.hpp"

namespace {

using namespace ltp::protocol;

bool same(const JointReference& a, const JointReference& b) {
  return a.q_ref_rad == b.q_ref_rad && a.qd_ref_rad_s == b.qd_ref_rad_s &&
         a.gravity_torque_nm == b.gravity_torque_nm && a.model_torque_nm == b.model_torque_nm &&
         a.inertia_kgm2 == b.inertia_kgm2 && a.coupled_momentum_nms == b.coupled_momentum_nms;
}

// Identifier blocks the protocol uses, for the biased frame generator.
constexpr uint32_t kBases[] = {kIdEmergencyStop,
                               kIdFaultReportBase + 1,
                               kIdModeCommand,
                               kIdSync,
                               kIdReferenceFdBase,
                               kIdReferenceClassicBase,
                               kIdReferenceClassicBase + 8,
                               kIdStateBase + 1,
                               kIdParameterRequestBase + 1,
                               kIdParameterResponseBase + 7};

struct JointCheck {
  JointLink link;
  uint32_t rejected = 0;
  void feed(const CanFrame& f) {
    const JointReference before = link.reference();
    JointEvent e = JointEvent::reference;  // overwritten by receive
    const DecodeStatus s = link.receive(f, e);
    if (s != DecodeStatus::ok) {
      ++rejected;
      LTP_FUZZ_CHECK(e == JointEvent::none);
    }
    if (e != JointEvent::reference) LTP_FUZZ_CHECK(same(before, link.reference()));
    LTP_FUZZ_CHECK(link.errors().total() == rejected);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  ltp::fuzz::Input in(data, size);
  JointCheck joints[] = {{JointLink(1, Profile::fd)},      {JointLink(7, Profile::fd)},
                         {JointLink(14, Profile::fd)},     {JointLink(1, Profile::classic)},
                         {JointLink(7, Profile::classic)}, {JointLink(14, Profile::classic)}};
  HostLink host(static_cast<uint8_t>(1 + in.byte() % kMaxJoints));
  uint32_t host_rejected = 0;
  while (!in.empty()) {
    const CanFrame f =
        in.frame(kBases[in.byte() % (sizeof kBases / sizeof kBases[0])] + (in.byte() % 8));
    for (JointCheck& j : joints) j.feed(f);
    HostEvent e = HostEvent::state;
    const DecodeStatus s = host.receive(f, e);
    if (s != DecodeStatus::ok) {
      ++host_rejected;
      LTP_FUZZ_CHECK(e == HostEvent::none);
    }
    LTP_FUZZ_CHECK(host.errors().total() == host_rejected);
    for (uint8_t j = 1; j <= kMaxJoints; ++j) {
      const JointState& st = host.state(j);
      LTP_FUZZ_CHECK(static_cast<uint8_t>(st.mode) < kJointModeCount);
    }
  }
  return 0;
}
