// JointNode's receive path with ticks in between, in both profiles. For any stream of frames,
// ticks and board inputs: no undefined behaviour or out-of-bounds access (the parameter
// server's block buffer, the transmit queue); the queue never holds more than its capacity;
// every frame it sends is well formed and decodes on the host side; the current command stays
// within the module's current limit.
#include "fuzz_input.hpp"
#include "ltp/node/joint_node.hpp"

namespace {

using namespace ltp::protocol;

constexpr uint32_t kBases[] = {kIdEmergencyStop,
                               kIdModeCommand,
                               kIdSync,
                               kIdReferenceFdBase,
                               kIdReferenceClassicBase,
                               kIdParameterRequestBase + 1,
                               kIdParameterRequestBase + 3,
                               kIdStateBase + 1};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  ltp::fuzz::Input in(data, size);
  const Profile profile = (in.byte() & 1) != 0 ? Profile::fd : Profile::classic;
  ltp::node::JointNode node(3, profile);
  HostLink host(kMaxJoints);
  uint32_t tick = 1;
  int32_t encoder = 0;
  while (!in.empty()) {
    const uint8_t what = in.byte();
    if (what < 160) {
      const CanFrame f =
          in.frame(kBases[what % (sizeof kBases / sizeof kBases[0])] + (in.byte() % 4));
      (void)node.receive(f, tick);
    } else {
      // A few ticks with the encoder moving by a fuzzed step (stays within the soft limits
      // mostly, crosses them sometimes) and a fuzzed current measurement.
      encoder += static_cast<int8_t>(in.byte());
      ltp::joint::BoardInputs inputs;
      inputs.encoder_counts = encoder;
      inputs.motor_current_a = ltp::fx::Q16::from_raw(static_cast<int16_t>(in.u16()) * 4);
      const int ticks = 1 + what % 8;
      for (int i = 0; i < ticks; ++i) {
        inputs.tick_count = tick++;
        const ltp::fx::Q16 current = node.tick(inputs);
        const ltp::fx::Q16 limit = node.module().parameters().current_limit_a;
        LTP_FUZZ_CHECK(current <= limit && current >= ltp::fx::neg(limit));
      }
    }
    LTP_FUZZ_CHECK(node.queued_frames() <= ltp::node::JointNode::kTransmitQueueFrames);
    CanFrame out;
    while (node.next_transmit(out)) {
      LTP_FUZZ_CHECK(is_well_formed(out));
      LTP_FUZZ_CHECK(out.fd == (profile == Profile::fd));
      HostEvent e;
      LTP_FUZZ_CHECK(host.receive(out, e) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(e != HostEvent::none);
    }
  }
  return 0;
}
