// Host cost of the codec and the joint node (Google Benchmark). Full runs by hand:
//   build/<tree>/bin/protocol_benchmark
// ctest runs a short smoke pass only; the figures are in docs/protocol.md.
#include <benchmark/benchmark.h>

#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/bit_timing.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"

namespace {

using namespace ltp::protocol;
using ltp::fx::Q16;

JointReference reference() {
  JointReference r;
  r.q_ref_rad = Q16::from_real(0.25);
  r.qd_ref_rad_s = Q16::from_real(0.5);
  r.gravity_torque_nm = Q16::from_real(0.75);
  r.model_torque_nm = Q16::from_real(-0.125);
  r.inertia_kgm2 = ltp::fx::Q<26>::from_real(0.0625);
  r.coupled_momentum_nms = ltp::fx::Q24::from_real(0.03125);
  return r;
}

void BM_EncodeState(benchmark::State& state) {
  JointState s;
  s.joint = 3;
  s.q_rad = Q16::from_real(1.2345);
  s.qd_rad_s = Q16::from_real(-0.5);
  s.tau_ext_nm = Q16::from_real(0.7);
  for (auto _ : state) {
    benchmark::DoNotOptimize(s);
    CanFrame f = encode(Profile::fd, s);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_EncodeState);

void BM_DecodeState(benchmark::State& state) {
  JointState s;
  s.joint = 3;
  s.q_rad = Q16::from_real(1.2345);
  const CanFrame f = encode(Profile::fd, s);
  for (auto _ : state) {
    JointState out;
    benchmark::DoNotOptimize(decode(f, out));
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_DecodeState);

// All reference frames of one cycle; argument: joints; second: 1 FD, 0 classic.
void BM_EncodeReferences(benchmark::State& state) {
  const auto joints = static_cast<uint8_t>(state.range(0));
  const Profile profile = state.range(1) != 0 ? Profile::fd : Profile::classic;
  JointReference refs[kMaxJoints];
  for (auto& r : refs) r = reference();
  CanFrame frames[kClassicReferenceChunks];
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_references(profile, 7, refs, joints, frames));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeReferences)->Args({7, 1})->Args({14, 1})->Args({7, 0});

// One joint's link receiving a whole cycle (Sync + every reference frame).
void BM_JointLinkCycle(benchmark::State& state) {
  const Profile profile = state.range(0) != 0 ? Profile::fd : Profile::classic;
  JointReference refs[kMaxJoints];
  for (auto& r : refs) r = reference();
  CanFrame frames[1 + kClassicReferenceChunks];
  frames[0] = encode(profile, Sync{7});
  const uint8_t n = encode_references(profile, 7, refs, 7, &frames[1]);
  JointLink link(7, profile);
  for (auto _ : state) {
    for (uint8_t i = 0; i <= n; ++i) {
      JointEvent e;
      benchmark::DoNotOptimize(link.receive(frames[i], e));
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_JointLinkCycle)->Arg(1)->Arg(0);

// A joint node's share of one host cycle at 4 kHz ticks and a 1 kHz host: the cycle's frames
// received, four module ticks, the state frame taken from the queue.
void BM_JointNodeCycle(benchmark::State& state) {
  JointReference refs[kMaxJoints];
  for (auto& r : refs) r = reference();
  ltp::node::JointNode node(3, Profile::fd);
  uint32_t tick = 0;
  uint8_t sequence = 0;
  for (auto _ : state) {
    CanFrame frames[1 + kClassicReferenceChunks];
    frames[0] = encode(Profile::fd, Sync{sequence});
    const uint8_t n = encode_references(Profile::fd, sequence, refs, 7, &frames[1]);
    ++sequence;
    for (uint8_t i = 0; i <= n; ++i) benchmark::DoNotOptimize(node.receive(frames[i], tick));
    for (int t = 0; t < 4; ++t) {
      ltp::joint::BoardInputs in;
      in.tick_count = tick++;
      benchmark::DoNotOptimize(node.tick(in));
    }
    CanFrame out;
    while (node.next_transmit(out)) benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_JointNodeCycle);

void BM_ExactFrameBits64(benchmark::State& state) {
  JointReference refs[kMaxJoints];
  for (auto& r : refs) r = reference();
  CanFrame frames[kClassicReferenceChunks];
  encode_references(Profile::fd, 1, refs, 5, frames);
  for (auto _ : state) {
    benchmark::DoNotOptimize(exact_frame_bits(frames[0]));
  }
}
BENCHMARK(BM_ExactFrameBits64);

}  // namespace

BENCHMARK_MAIN();
